//! Tables: one type that every table of the figures is built as, rendered as markdown (the
//! committed `figures/*.md`) and as HTML (the report), so neither is parsed back from the other.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::store::{StoreError, write_atomic};

/// A column's alignment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// Text.
    Left,
    /// Numbers.
    Right,
}

/// A table: named, aligned columns and rows of cells (already formatted).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    columns: Vec<(String, Align)>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these columns.
    pub fn new(columns: &[(&str, Align)]) -> Self {
        Table { columns: columns.iter().map(|(n, a)| (n.to_string(), *a)).collect(), rows: vec![] }
    }

    /// Appends a row.
    ///
    /// # Panics
    /// When the row does not have one cell per column.
    pub fn row(&mut self, cells: Vec<String>) {
        assert_eq!(cells.len(), self.columns.len(), "one cell per column: {cells:?}");
        self.rows.push(cells);
    }

    /// The rows.
    pub fn rows(&self) -> &[Vec<String>] {
        &self.rows
    }

    /// A pipe table, one line per row, without a final newline.
    pub fn markdown(&self) -> String {
        let line = |cells: &mut dyn Iterator<Item = &str>| {
            let cells: Vec<&str> = cells.collect();
            format!("| {} |", cells.join(" | "))
        };
        let mut out = line(&mut self.columns.iter().map(|c| c.0.as_str()));
        out.push('\n');
        out.push('|');
        for (_, a) in &self.columns {
            out.push_str(if *a == Align::Right { "---:|" } else { "---|" });
        }
        for r in &self.rows {
            out.push('\n');
            out.push_str(&line(&mut r.iter().map(String::as_str)));
        }
        out
    }

    /// An HTML `<table>`; cells get [`inline_html`].
    pub fn html(&self) -> String {
        let mut html = String::from("<table>\n<tr>");
        for (name, _) in &self.columns {
            let _ = write!(html, "<th>{}</th>", inline_html(name));
        }
        html.push_str("</tr>\n");
        for r in &self.rows {
            html.push_str("<tr>");
            for ((_, a), c) in self.columns.iter().zip(r) {
                let class = if *a == Align::Right { " class=\"num\"" } else { "" };
                let _ = write!(html, "<td{class}>{}</td>", inline_html(c));
            }
            html.push_str("</tr>\n");
        }
        html.push_str("</table>\n");
        html
    }
}

/// Shows HTML in an evcxr notebook cell (evcxr renders what it prints between these markers).
fn evcxr_html(html: &str) {
    println!("EVCXR_BEGIN_CONTENT text/html\n{html}\nEVCXR_END_CONTENT");
}

impl Table {
    /// Shows the table in an evcxr notebook as an HTML table.
    pub fn evcxr_display(&self) {
        evcxr_html(&self.html());
    }
}

impl TableDoc {
    /// Shows the document in an evcxr notebook as HTML: paragraphs, headings, images and tables.
    pub fn evcxr_display(&self) {
        evcxr_html(&self.html());
    }
}

impl std::fmt::Display for Table {
    /// The markdown, with a final newline.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}", self.markdown())
    }
}

/// One part of a table document.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// A paragraph (a caption or a note; `code`, **bold** and `[links](target)` allowed).
    Text(String),
    /// A table.
    Table(Table),
    /// A heading of level 1–4.
    Heading(u8, String),
    /// An image: its alternative text and its path relative to the document.
    Image(String, String),
    /// A bulleted list, one item per string (inline markup as in [`Block::Text`]).
    Bullets(Vec<String>),
}

/// A table document: paragraphs and tables, in order (what one `figures/*.md` file holds).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TableDoc(pub Vec<Block>);

impl TableDoc {
    /// A caption and one table.
    pub fn captioned(caption: impl Into<String>, table: Table) -> Self {
        TableDoc(vec![Block::Text(caption.into()), Block::Table(table)])
    }

    /// Markdown: the blocks separated by blank lines, ending with a newline.
    pub fn markdown(&self) -> String {
        let parts: Vec<String> = self
            .0
            .iter()
            .map(|b| match b {
                Block::Text(t) => t.clone(),
                Block::Table(t) => t.markdown(),
                Block::Heading(level, t) => format!("{} {t}", "#".repeat(usize::from((*level).clamp(1, 4)))),
                Block::Image(alt, src) => format!("![{alt}]({src})"),
                Block::Bullets(items) => {
                    items.iter().map(|i| format!("- {i}")).collect::<Vec<_>>().join("\n")
                }
            })
            .collect();
        parts.join("\n\n") + "\n"
    }

    /// HTML: paragraphs (`<p>`, the paragraph's lines joined) and tables.
    pub fn html(&self) -> String {
        let mut html = String::new();
        for b in &self.0 {
            match b {
                Block::Text(t) => {
                    let joined: Vec<&str> = t.lines().map(str::trim).collect();
                    let _ = writeln!(html, "<p>{}</p>", inline_html(&joined.join(" ")));
                }
                Block::Table(t) => html.push_str(&t.html()),
                Block::Heading(level, t) => {
                    let l = (*level).clamp(1, 4);
                    let _ = writeln!(html, "<h{l}>{}</h{l}>", inline_html(t));
                }
                Block::Image(alt, src) => {
                    let _ = writeln!(
                        html,
                        "<figure><img src=\"{0}\" alt=\"{1}\"><figcaption>{1}</figcaption></figure>",
                        escape_html(src),
                        escape_html(alt)
                    );
                }
                Block::Bullets(items) => {
                    html.push_str("<ul>\n");
                    for i in items {
                        let _ = writeln!(html, "<li>{}</li>", inline_html(i));
                    }
                    html.push_str("</ul>\n");
                }
            }
        }
        html
    }
}

/// Writes `doc` as markdown to `md_path` and as an HTML fragment beside it (`.html`, what the
/// report embeds); returns both paths.
///
/// # Errors
/// A failed write.
pub fn write_doc(doc: &TableDoc, md_path: &Path) -> Result<Vec<PathBuf>, StoreError> {
    let html_path = md_path.with_extension("html");
    write_atomic(md_path, doc.markdown().as_bytes())?;
    write_atomic(&html_path, doc.html().as_bytes())?;
    Ok(vec![md_path.to_path_buf(), html_path])
}

/// Escapes text for HTML.
pub fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A cell or paragraph as HTML: escaped, with `code`, **bold** and `[text](target)` links
/// marked up.
pub fn inline_html(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in escape_html(s).split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            for (j, b) in links_html(part).split("**").enumerate() {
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

/// Markdown links `[text](target)` in already escaped text as `<a href>`; any other bracket is
/// left as it is.
fn links_html(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(open) = rest.find('[') {
        let after = &rest[open + 1..];
        let link = after.find("](").and_then(|mid| {
            let target = &after[mid + 2..];
            target.find(')').map(|close| (&after[..mid], &target[..close], mid + 2 + close + 1))
        });
        match link {
            Some((text, target, used)) if !text.contains('[') && !target.contains(' ') => {
                out.push_str(&rest[..open]);
                let _ = write!(out, "<a href=\"{target}\">{text}</a>");
                rest = &after[used..];
            }
            _ => {
                out.push_str(&rest[..=open]);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_table_renders_as_markdown_and_html() {
        let mut t = Table::new(&[("loss", Align::Left), ("win rate", Align::Right)]);
        t.row(vec!["Ada-DPO".into(), "61.2%".into()]);
        t.row(vec!["`a<b`".into(), "**1**".into()]);
        let doc = TableDoc::captioned("Caption with `code`.", t);
        assert_eq!(
            doc.markdown(),
            "Caption with `code`.\n\n| loss | win rate |\n|---|---:|\n| Ada-DPO | 61.2% |\n| `a<b` | **1** |\n"
        );
        let html = doc.html();
        assert!(
            html.starts_with("<p>Caption with <code>code</code>.</p>\n<table>\n<tr><th>loss</th>"),
            "{html}"
        );
        assert!(html.contains("<td><code>a&lt;b</code></td><td class=\"num\"><b>1</b></td>"), "{html}");
    }

    #[test]
    fn headings_images_lists_and_links_render_in_both_forms() {
        let doc = TableDoc(vec![
            Block::Heading(2, "Table 1".into()),
            Block::Image("Figure 2".into(), "figures/paper/fig2.png".into()),
            Block::Bullets(vec!["see [the table](figures/t.md)".into(), "a [bracket] alone".into()]),
        ]);
        assert_eq!(
            doc.markdown(),
            "## Table 1\n\n![Figure 2](figures/paper/fig2.png)\n\n- see [the table](figures/t.md)\n- a [bracket] alone\n"
        );
        let html = doc.html();
        assert!(html.contains("<h2>Table 1</h2>"), "{html}");
        assert!(html.contains("<img src=\"figures/paper/fig2.png\" alt=\"Figure 2\">"), "{html}");
        assert!(html.contains("<li>see <a href=\"figures/t.md\">the table</a></li>"), "{html}");
        assert!(html.contains("<li>a [bracket] alone</li>"), "{html}");
    }

    #[test]
    #[should_panic(expected = "one cell per column")]
    fn a_row_of_the_wrong_width_is_refused() {
        Table::new(&[("a", Align::Left)]).row(vec![]);
    }
}
