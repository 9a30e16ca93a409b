//! What the HTML builder's modules share: [`HtmlError`], [`escape`] and the checks of
//! inline SVG; a leaf of [`crate::html`].

use std::path::PathBuf;
use thiserror::Error;

/// Why a report could not be built or written.
#[derive(Debug, Error)]
pub enum HtmlError {
    /// A table row with the wrong number of cells.
    #[error("a table row has {actual} cells, the header has {expected}")]
    RowLength {
        /// Cells in the header.
        expected: usize,
        /// Cells in the row.
        actual: usize,
    },
    /// Markup given as an SVG figure that is not a plain `<svg>…</svg>` document.
    #[error("not an inline SVG figure: {reason}")]
    BadSvg {
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A column named for filtering that the table does not have.
    #[error("the table has no column {column:?}")]
    NoColumn {
        /// The heading asked for.
        column: String,
    },
    /// The report could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// Escapes text for HTML element content and attribute values: `& < > " '`.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

pub(super) fn check_svg(svg: &str) -> Result<(), HtmlError> {
    let s = svg.trim();
    let lower = s.to_ascii_lowercase();
    let reason = if !lower.starts_with("<svg") {
        Some("it must start with <svg")
    } else if !lower.ends_with("</svg>") {
        Some("it must end with </svg>")
    } else if lower.contains("<script") || lower.contains("javascript:") {
        Some("scripts are not allowed")
    } else if lower.contains("<foreignobject") {
        Some("foreignObject is not allowed")
    } else if ["href=\"http", "href='http", "url(http", "@import"]
        .iter()
        .any(|p| lower.contains(p))
    {
        Some("external references are not allowed")
    } else {
        None
    };
    reason.map_or(Ok(()), |reason| Err(HtmlError::BadSvg { reason }))
}

/// The SVG as inline markup: without an XML prolog or the namespace attribute (HTML puts
/// `<svg>` in the SVG namespace by itself).
pub(super) fn inline_svg(svg: &str) -> String {
    let mut s = svg.trim();
    if s.starts_with("<?xml") {
        s = s.find("?>").map_or(s, |i| s[i + 2..].trim_start());
    }
    s.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}
