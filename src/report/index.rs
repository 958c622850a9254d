//! The static HTML report CI renders: `reports/index.html`, opening with the reproduction report
//! ([`super::reproduction`], its summary table first, figures inline), then each executed
//! notebook's HTML, every figure and every table drawn into `reports/figures/` (each table
//! embedded from the HTML fragment its [`crate::figures::table::TableDoc`] wrote beside its
//! markdown).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::store::{StoreError, write_atomic};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io { path: path.to_path_buf(), source }
}

pub use crate::figures::table::{escape_html as escape, inline_html as inline};

fn sorted_files(dir: &Path, ext: &str) -> Result<Vec<PathBuf>, StoreError> {
    if !dir.is_dir() {
        return Ok(vec![]);
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    Ok(v)
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1280px;margin:2em auto;padding:0 1em;color:#222}\
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}figure{margin:1.5em 0}\
img{max-width:100%;border:1px solid #eee}table{border-collapse:collapse;margin:1em 0}\
td,th{border:1px solid #ccc;padding:.3em .6em;text-align:right}th{background:#f4f4f4}\
td:first-child,th:first-child,td:nth-child(2){text-align:left}.missing{color:#a33}code{background:#f4f4f4}";

/// Writes `<out>/index.html`: the reproduction report's HTML when given (first: its summary
/// table is the first thing a reader sees), the notebooks found as `<out>/*.html` (other than
/// the index), the figures of `<out>/figures/` and `<out>/figures/paper/` (PNG and GIF, each
/// linking its SVG) and their markdown tables; `missing` lists figures not drawn. Returns the
/// index's path.
pub fn write_index(out: &Path, missing: &[String], report: Option<&str>) -> Result<PathBuf, StoreError> {
    let figure_dir = out.join("figures");
    std::fs::create_dir_all(&figure_dir).map_err(io(&figure_dir))?;
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>adapref report</title><style>{STYLE}</style></head><body>\n\
         <h1>adapref: Adaptive Preference Scaling for RLHF, reproduced</h1>\n\
         <p>Built from the frames under <code>data/</code> by adapref {}. Every number below comes from a run \
         recorded there; runs smaller than the paper's say so in their captions.</p>\n",
        env!("CARGO_PKG_VERSION")
    );
    if let Some(report) = report {
        html.push_str("<section id=\"report\">\n");
        html.push_str(report);
        html.push_str("</section>\n");
    }
    html.push_str("<h2>Notebooks</h2>\n<ul>\n");
    for nb in sorted_files(out, "html")? {
        let name = nb.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name != "index.html" {
            let _ = writeln!(html, "<li><a href=\"{0}\">{0}</a></li>", escape(&name));
        }
    }
    html.push_str("</ul>\n<h2>Figures</h2>\n");
    let sub = crate::figures::PAPER_STUDY;
    let in_dirs = |ext: &str| -> Result<Vec<(String, PathBuf)>, StoreError> {
        let mut v: Vec<(String, PathBuf)> = vec![];
        for (prefix, dir) in [("", figure_dir.clone()), (sub, figure_dir.join(sub))] {
            for f in sorted_files(&dir, ext)? {
                let name = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                v.push((if prefix.is_empty() { name } else { format!("{prefix}/{name}") }, f));
            }
        }
        Ok(v)
    };
    for ext in ["png", "gif"] {
        for (name, f) in in_dirs(ext)? {
            let svg = f.with_extension("svg");
            let link = if svg.exists() {
                let s = format!("{}.svg", name.trim_end_matches(&format!(".{ext}")));
                format!(" (<a href=\"figures/{}\">SVG</a>)", escape(&s))
            } else {
                String::new()
            };
            let _ = writeln!(
                html,
                "<figure><img src=\"figures/{0}\" alt=\"{0}\"><figcaption><code>{0}</code>{link}</figcaption></figure>",
                escape(&name)
            );
        }
    }
    html.push_str("<h2>Tables</h2>\n");
    // Every table is written twice by the figures, from one `TableDoc`: markdown (`.md`) and the
    // HTML fragment beside it (`.html`), which is embedded here; nothing is parsed back.
    for (name, t) in in_dirs("md")? {
        let fragment = t.with_extension("html");
        let body = if fragment.exists() {
            std::fs::read_to_string(&fragment).map_err(io(&fragment))?
        } else {
            let text = std::fs::read_to_string(&t).map_err(io(&t))?;
            format!("<pre>{}</pre>\n", escape(&text))
        };
        let _ = writeln!(html, "<h3><code>{}</code></h3>\n{body}", escape(&name));
    }
    if !missing.is_empty() {
        html.push_str("<h2>Not drawn yet (data missing)</h2>\n<ul class=\"missing\">\n");
        for m in missing {
            let _ = writeln!(html, "<li>{}</li>", inline(m));
        }
        html.push_str("</ul>\n");
    }
    html.push_str("</body></html>\n");
    let index = out.join("index.html");
    write_atomic(&index, html.as_bytes())?;
    Ok(index)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_links_notebooks_figures_and_tables() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("reports");
        let figs = out.join("figures");
        std::fs::create_dir_all(&figs).unwrap();
        std::fs::write(out.join("01_loss.html"), "<html></html>").unwrap();
        std::fs::write(figs.join("fig1.png"), b"png").unwrap();
        std::fs::write(figs.join("fig1.svg"), "<svg/>").unwrap();
        let mut t = crate::figures::table::Table::new(&[("m", crate::figures::table::Align::Left)]);
        t.row(vec!["Pref".into()]);
        let doc = crate::figures::table::TableDoc::captioned("A `caption`.", t);
        crate::figures::table::write_doc(&doc, &figs.join("table_x.md")).unwrap();
        std::fs::write(figs.join("table_old.md"), "| a<b |\n").unwrap();
        let index =
            write_index(&out, &["Figure 3: needs the language runs".into()], Some("<h2>Summary</h2>"))
                .unwrap();
        let html = std::fs::read_to_string(index).unwrap();
        for want in [
            "href=\"01_loss.html\"",
            "src=\"figures/fig1.png\"",
            "figures/fig1.svg",
            "<td>Pref</td>",
            "<p>A <code>caption</code>.</p>",
            "<pre>| a&lt;b |",
            "Figure 3",
            "<section id=\"report\">\n<h2>Summary</h2>",
        ] {
            assert!(html.contains(want), "{want} in {html}");
        }
    }
}
