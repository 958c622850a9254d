//! The static HTML report CI renders: `reports/index.html` linking each executed notebook's
//! HTML, every figure and every table (rendered from markdown) drawn into `reports/figures/`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::store::{StoreError, write_atomic};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io { path: path.to_path_buf(), source }
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Inline markdown of table cells and paragraphs: `code` and **bold**, the rest escaped.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in escape(s).split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            for (j, b) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<b>{b}</b>");
                } else {
                    out.push_str(b);
                }
            }
        }
    }
    out
}

/// Renders the markdown our tables use (paragraphs and pipe tables) as HTML.
pub fn markdown_to_html(md: &str) -> String {
    let mut html = String::new();
    let lines: Vec<&str> = md.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim();
        if line.starts_with('|') {
            let cells = |l: &str| -> Vec<String> {
                l.trim().trim_matches('|').split('|').map(|c| inline(c.trim())).collect()
            };
            html.push_str("<table>\n<tr>");
            for c in cells(line) {
                let _ = write!(html, "<th>{c}</th>");
            }
            html.push_str("</tr>\n");
            i += 1;
            if lines.get(i).is_some_and(|l| l.trim().starts_with("|-") || l.trim().starts_with("|:")) {
                i += 1;
            }
            while i < lines.len() && lines[i].trim().starts_with('|') {
                html.push_str("<tr>");
                for c in cells(lines[i]) {
                    let _ = write!(html, "<td>{c}</td>");
                }
                html.push_str("</tr>\n");
                i += 1;
            }
            html.push_str("</table>\n");
        } else if line.is_empty() {
            i += 1;
        } else {
            let mut para = vec![line];
            i += 1;
            while i < lines.len() && !lines[i].trim().is_empty() && !lines[i].trim().starts_with('|') {
                para.push(lines[i].trim());
                i += 1;
            }
            let _ = writeln!(html, "<p>{}</p>", inline(&para.join(" ")));
        }
    }
    html
}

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

/// Writes `<out>/index.html`: the notebooks found as `<out>/*.html` (other than the index),
/// the figures of `<out>/figures/` (PNG and GIF, each linking its SVG) and its markdown
/// tables; `missing` lists figures not drawn. Returns the index's path.
pub fn write_index(out: &Path, missing: &[String]) -> Result<PathBuf, StoreError> {
    let figure_dir = out.join("figures");
    std::fs::create_dir_all(&figure_dir).map_err(io(&figure_dir))?;
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>adapref report</title><style>{STYLE}</style></head><body>\n\
         <h1>adapref: Adaptive Preference Scaling for RLHF, reproduced</h1>\n\
         <p>Built from the frames under <code>data/</code> by adapref {}. Every number below comes from a run \
         recorded there; runs smaller than the paper's say so in their captions.</p>\n",
        env!("CARGO_PKG_VERSION")
    );
    html.push_str("<h2>Notebooks</h2>\n<ul>\n");
    for nb in sorted_files(out, "html")? {
        let name = nb.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name != "index.html" {
            let _ = writeln!(html, "<li><a href=\"{0}\">{0}</a></li>", escape(&name));
        }
    }
    html.push_str("</ul>\n<h2>Figures</h2>\n");
    for ext in ["png", "gif"] {
        for f in sorted_files(&figure_dir, ext)? {
            let name = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let svg = f.with_extension("svg");
            let link = if svg.exists() {
                let s = svg.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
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
    for t in sorted_files(&figure_dir, "md")? {
        let text = std::fs::read_to_string(&t).map_err(io(&t))?;
        let name = t.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let _ = writeln!(html, "<h3><code>{}</code></h3>\n{}", escape(&name), markdown_to_html(&text));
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
    fn markdown_tables_and_paragraphs_become_html() {
        let md = "Caption with `code` & **bold**.\n\n| a | b |\n|---|---:|\n| x<y | 2 |\n";
        let html = markdown_to_html(md);
        assert!(html.contains("<p>Caption with <code>code</code> &amp; <b>bold</b>.</p>"), "{html}");
        assert!(html.contains("<tr><th>a</th><th>b</th></tr>"), "{html}");
        assert!(html.contains("<tr><td>x&lt;y</td><td>2</td></tr>"), "{html}");
        assert!(!html.contains("---"), "the rule row is not a row: {html}");
    }

    #[test]
    fn index_links_notebooks_figures_and_tables() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("reports");
        let figs = out.join("figures");
        std::fs::create_dir_all(&figs).unwrap();
        std::fs::write(out.join("01_loss.html"), "<html></html>").unwrap();
        std::fs::write(figs.join("fig1.png"), b"png").unwrap();
        std::fs::write(figs.join("fig1.svg"), "<svg/>").unwrap();
        std::fs::write(figs.join(crate::store::file::TABLE_MD), "| m | r |\n|---|---|\n| Pref | 1 |\n")
            .unwrap();
        let index = write_index(&out, &["Figure 3: needs issue 7".into()]).unwrap();
        let html = std::fs::read_to_string(index).unwrap();
        for want in [
            "href=\"01_loss.html\"",
            "src=\"figures/fig1.png\"",
            "figures/fig1.svg",
            "<td>Pref</td>",
            "Figure 3",
        ] {
            assert!(html.contains(want), "{want} in {html}");
        }
    }
}
