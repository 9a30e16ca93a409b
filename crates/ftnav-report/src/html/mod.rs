//! A self-contained HTML report: one file with inline CSS and inline SVG figures, no
//! external resources, readable offline and printable, and readable without script.
//!
//! Opt-ins for a report that a reader explores: markup made by this crate added as it is
//! (`raw_html`: the episode replay, links); figures embedded gzip-compressed and
//! base64-encoded, inflated by a few lines of inline script with the browser's own
//! `DecompressionStream` ([`HtmlReport::compress_figures`]; without JavaScript the
//! figure's SVG file beside the report is shown instead); tables sortable by any column
//! and filterable by some ([`Table::sortable`], [`Table::filterable`]; the script is
//! added only when a table asks for it); a first screen above the contents
//! ([`HtmlReport::glance`]); collapsed `<details>` blocks ([`Section::details`]).
//!
//! Build it top-down: [`HtmlReport::new`], then paragraphs and [`HtmlReport::section`]s
//! holding paragraphs, [`Table`]s, figures, preformatted blocks, lists, details and
//! subsections; [`HtmlReport::render`] gives the text and [`HtmlReport::write`] writes it
//! atomically. All text is escaped; the table of contents lists every section and
//! subsection, whose anchors are made from their headings (made unique; [`anchor`] gives
//! the anchor of a heading that occurs once). Figures and tables are numbered in order of
//! appearance.
//!
//! ```
//! use ftnav_report::html::{Cell, CellClass, HtmlReport, Table};
//! let mut report = HtmlReport::new("ftnav: robustness");
//! let mut table = Table::new(["policy", "fault", "survival"]);
//! table.caption("Survival over 100 episodes");
//! table.row([Cell::new("simple"), Cell::new("none"), Cell::marked("84 %", CellClass::Reproduced)]).unwrap();
//! report.section("Results").paragraph("All numbers are from the test maze.").table(table);
//! let html = report.render();
//! assert!(html.contains("<h2 id=\"results\">Results</h2>"));
//! ```

use crate::figures::write_atomic;
use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::Path;

mod blocks;
mod common;
mod table;
use blocks::Block;
pub use blocks::{Blocks, Glance, Section};
pub use common::{escape, HtmlError};
use table::{render_table, TABLES_JS};
pub use table::{Cell, CellClass, Table};

/// A self-contained HTML report.
#[derive(Clone, Debug, PartialEq)]
pub struct HtmlReport {
    title: String,
    compress_figures: bool,
    glance: Option<Glance>,
    intro: Vec<Block>,
    sections: Vec<Section>,
}

const CSS: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;line-height:1.5;color:#222;\
max-width:1100px;margin:2em auto;padding:0 1em}\
h1{font-size:1.8em;margin-bottom:.3em}h2{margin-top:2em;border-bottom:1px solid #ccc}\
nav{background:#f6f6f6;padding:.5em 1em;border-radius:4px}nav ul{margin:.2em 0}\
table{border-collapse:collapse;margin:1em 0}caption{caption-side:top;text-align:left;\
font-weight:600;padding-bottom:.3em}th,td{border:1px solid #bbb;padding:.25em .6em;\
text-align:left;vertical-align:top}th{background:#eee}\
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\
td.reproduced{background:#dcf1d8}td.not-reproduced{background:#f8d7d4}\
td.partial{background:#fbefc9}\
figure{margin:1.5em 0}figure svg{max-width:100%;height:auto;display:block}\
figure img{max-width:100%}\
figcaption{font-size:.95em;color:#444;margin-top:.4em}\
pre{background:#f4f4f4;padding:.7em;overflow-x:auto;white-space:pre-wrap}\
.glance{display:grid;grid-template-columns:minmax(0,5fr) minmax(0,6fr);gap:1.5em;\
align-items:start}.glance figure{margin:0}.glance table{margin:.4em 0}.glance p{margin:.5em 0}\
@media (max-width:900px){.glance{grid-template-columns:minmax(0,1fr)}}\
details{border:1px solid #ddd;border-radius:4px;padding:.2em .8em;margin:.4em 0}\
summary{cursor:pointer;font-weight:600}\
th button.sort{font:inherit;color:inherit;background:none;border:0;padding:0;cursor:pointer;\
text-align:left}th[aria-sort=ascending] button.sort::after{content:' \\25B2'}\
th[aria-sort=descending] button.sort::after{content:' \\25BC'}\
.table-filter{display:flex;flex-wrap:wrap;gap:1em;margin-top:1em;font-size:.95em}\
@media print{nav,.table-filter{display:none}figure,table{break-inside:avoid}}";

struct Counters {
    figures: usize,
    tables: usize,
    /// Figures are embedded compressed.
    compress: bool,
}

/// Inflates every `div[data-svgz]` (a base64 gzip-compressed SVG) in place.
const INFLATE_FIGURES_JS: &str = "(function(){document.querySelectorAll('div[data-svgz]')\
.forEach(function(d){var b=atob(d.getAttribute('data-svgz'));var u=new Uint8Array(b.length);\
for(var i=0;i<b.length;i++){u[i]=b.charCodeAt(i);}new Response(new Blob([u]).stream()\
.pipeThrough(new DecompressionStream('gzip'))).text().then(function(t){d.innerHTML=t;\
d.removeAttribute('data-svgz');});});}());";

/// The SVG gzip-compressed, base64-encoded.
fn compressed(svg: &str) -> String {
    use base64::Engine as _;
    use std::io::Write as _;
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(svg.as_bytes()).expect("writing to memory");
    base64::engine::general_purpose::STANDARD.encode(gz.finish().expect("writing to memory"))
}

impl HtmlReport {
    /// An empty report with this title.
    pub fn new(title: impl Into<String>) -> Self {
        HtmlReport {
            title: title.into(),
            compress_figures: false,
            glance: None,
            intro: Vec::new(),
            sections: Vec::new(),
        }
    }

    /// Embeds the figures gzip-compressed (base64) and adds the script that inflates them
    /// when the page opens; a figure added with [`Section::figure`] falls back to its SVG
    /// file in `figures/` without JavaScript. Figures' markup is mostly repeated
    /// attributes, so this makes a report with many figures several times smaller.
    pub fn compress_figures(&mut self) -> &mut Self {
        self.compress_figures = true;
        self
    }

    /// The first screen, shown under the title before everything else (created empty on
    /// the first call).
    pub fn glance(&mut self) -> &mut Glance {
        self.glance.get_or_insert_with(Glance::default)
    }

    /// Appends a paragraph before the first section.
    pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
        self.intro.push(Block::Paragraph(text.into()));
        self
    }

    /// Appends a top-level section and returns it.
    pub fn section(&mut self, heading: &str) -> &mut Section {
        self.sections.push(Section::new(heading));
        let last = self.sections.len() - 1;
        &mut self.sections[last]
    }

    /// The whole document.
    pub fn render(&self) -> String {
        let ids = assign_ids(&self.sections);
        let mut out = String::new();
        let title = escape(&self.title);
        let _ = write!(
            out,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>{title}</h1>\n"
        );
        let mut n = Counters {
            figures: 0,
            tables: 0,
            compress: self.compress_figures,
        };
        if let Some(g) = &self.glance {
            render_glance(g, &mut n, &mut out);
        }
        for b in &self.intro {
            render_block(b, &mut n, &mut out);
        }
        if !self.sections.is_empty() {
            out.push_str("<nav>\n<strong>Contents</strong>\n");
            render_toc(&self.sections, &ids, &mut out);
            out.push_str("</nav>\n");
        }
        let mut next = ids.iter();
        for s in &self.sections {
            render_section(s, 2, &mut next, &mut n, &mut out);
        }
        if self.compress_figures {
            let _ = writeln!(out, "<script>{INFLATE_FIGURES_JS}</script>");
        }
        if self.has_interactive_table() {
            let _ = writeln!(out, "<script>\n{TABLES_JS}</script>");
        }
        out.push_str("</body>\n</html>\n");
        out
    }

    /// Whether any table is sortable or filterable (the page then carries their script).
    fn has_interactive_table(&self) -> bool {
        fn any(blocks: &[Block]) -> bool {
            blocks.iter().any(|b| match b {
                Block::Table(t) => t.interactive(),
                Block::Details { body, .. } => any(&body.blocks),
                _ => false,
            })
        }
        fn in_section(s: &Section) -> bool {
            any(&s.blocks) || s.subsections.iter().any(in_section)
        }
        let glance = self
            .glance
            .as_ref()
            .is_some_and(|g| any(&g.text.blocks) || any(&g.aside.blocks));
        glance || any(&self.intro) || self.sections.iter().any(in_section)
    }

    /// Writes the document to `path` atomically (a temporary file beside it, then a
    /// rename), creating the parent folder if needed.
    pub fn write(&self, path: &Path) -> Result<(), HtmlError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| HtmlError::Io { path, source }
        };
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        write_atomic(path, self.render().as_bytes()).map_err(io(path))
    }
}

/// The anchor of every section in document order (depth first), unique.
fn assign_ids(sections: &[Section]) -> Vec<String> {
    fn walk(sections: &[Section], seen: &mut HashSet<String>, out: &mut Vec<String>) {
        for s in sections {
            let base = slug(&s.heading);
            let mut id = base.clone();
            let mut k = 2;
            while !seen.insert(id.clone()) {
                id = format!("{base}-{k}");
                k += 1;
            }
            out.push(id);
            walk(&s.subsections, seen, out);
        }
    }
    let mut out = Vec::new();
    walk(sections, &mut HashSet::new(), &mut out);
    out
}

/// The anchor (`id`) of a section or subsection whose heading occurs once in the
/// report: a link to `#` followed by it leads there.
pub fn anchor(heading: &str) -> String {
    slug(heading)
}

/// Lower-case letters and digits, other runs turned into one `-`.
fn slug(heading: &str) -> String {
    let mut s = String::new();
    for c in heading.chars() {
        if c.is_alphanumeric() {
            s.extend(c.to_lowercase());
        } else if !s.is_empty() && !s.ends_with('-') {
            s.push('-');
        }
    }
    let s = s.trim_end_matches('-');
    if s.is_empty() {
        "section".to_owned()
    } else {
        s.to_owned()
    }
}

fn render_toc(sections: &[Section], ids: &[String], out: &mut String) {
    fn walk<'a>(
        sections: &[Section],
        ids: &mut impl Iterator<Item = &'a String>,
        out: &mut String,
    ) {
        out.push_str("<ul>\n");
        for s in sections {
            let id = ids.next().map_or("", String::as_str);
            let _ = write!(out, "<li><a href=\"#{id}\">{}</a>", escape(&s.heading));
            if !s.subsections.is_empty() {
                walk(&s.subsections, ids, out);
            }
            out.push_str("</li>\n");
        }
        out.push_str("</ul>\n");
    }
    walk(sections, &mut ids.iter(), out);
}

fn render_section<'a>(
    s: &Section,
    level: usize,
    ids: &mut impl Iterator<Item = &'a String>,
    n: &mut Counters,
    out: &mut String,
) {
    let h = level.min(6);
    let id = ids.next().map_or("", String::as_str);
    let _ = writeln!(
        out,
        "<section>\n<h{h} id=\"{id}\">{}</h{h}>",
        escape(&s.heading)
    );
    for b in &s.blocks {
        render_block(b, n, out);
    }
    for sub in &s.subsections {
        render_section(sub, level + 1, ids, n, out);
    }
    out.push_str("</section>\n");
}

/// The first screen: two columns, its figures never compressed.
fn render_glance(g: &Glance, n: &mut Counters, out: &mut String) {
    let compress = std::mem::replace(&mut n.compress, false);
    out.push_str("<header class=\"glance\">\n<div class=\"glance-text\">\n");
    for b in &g.text.blocks {
        render_block(b, n, out);
    }
    out.push_str("</div>\n<div class=\"glance-aside\">\n");
    for b in &g.aside.blocks {
        render_block(b, n, out);
    }
    out.push_str("</div>\n</header>\n");
    n.compress = compress;
}

fn render_block(b: &Block, n: &mut Counters, out: &mut String) {
    match b {
        Block::Paragraph(t) => {
            let _ = writeln!(out, "<p>{}</p>", escape(t));
        }
        Block::Pre(t) => {
            let _ = writeln!(out, "<pre>{}</pre>", escape(t));
        }
        Block::List(items) => {
            out.push_str("<ul>\n");
            for i in items {
                let _ = writeln!(out, "<li>{}</li>", escape(i));
            }
            out.push_str("</ul>\n");
        }
        Block::Figure { svg, caption, file } => {
            n.figures += 1;
            let body = if n.compress {
                let fallback = file.as_deref().map_or(String::new(), |f| {
                    format!(
                        "<noscript><img src=\"figures/{}\" alt=\"{}\"></noscript>",
                        escape(f),
                        escape(caption)
                    )
                });
                format!(
                    "<div class=\"svgz\" data-svgz=\"{}\">{fallback}</div>",
                    compressed(svg)
                )
            } else {
                svg.clone()
            };
            let _ = writeln!(
                out,
                "<figure>\n{body}\n<figcaption><strong>Figure {}.</strong> {}</figcaption>\n</figure>",
                n.figures,
                escape(caption)
            );
        }
        Block::Raw(html) => out.push_str(html),
        Block::Details { summary, body } => {
            let _ = writeln!(out, "<details>\n<summary>{}</summary>", escape(summary));
            for b in &body.blocks {
                render_block(b, n, out);
            }
            out.push_str("</details>\n");
        }
        Block::Table(t) => {
            n.tables += 1;
            render_table(t, n.tables, out);
        }
    }
}

#[cfg(test)]
mod tests;
