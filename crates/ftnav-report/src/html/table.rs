//! Tables of the report: cells, the header row, and the two opt-ins a long table can
//! carry — sorting by any column and filtering by the values of some columns — which
//! a few lines of inline script ([`TABLES_JS`]) add when the page opens. Without script
//! the table is the same plain table.

use super::common::{escape, HtmlError};
use std::fmt::Write as _;

/// How a table cell is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellClass {
    /// A claim of the paper that the run reproduced (green).
    Reproduced,
    /// A claim the run did not reproduce (red).
    NotReproduced,
    /// A claim reproduced in part (amber).
    Partial,
    /// A number: right-aligned, tabular digits.
    Numeric,
}

impl CellClass {
    fn css(self) -> &'static str {
        match self {
            CellClass::Reproduced => "reproduced",
            CellClass::NotReproduced => "not-reproduced",
            CellClass::Partial => "partial",
            CellClass::Numeric => "num",
        }
    }
}

/// One table cell: text and an optional class.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cell {
    text: String,
    class: Option<CellClass>,
}

impl Cell {
    /// A plain cell.
    pub fn new(text: impl Into<String>) -> Self {
        Cell {
            text: text.into(),
            class: None,
        }
    }

    /// A right-aligned number.
    pub fn num(text: impl Into<String>) -> Self {
        Cell::marked(text, CellClass::Numeric)
    }

    /// A cell with a class (e.g. [`CellClass::Reproduced`]). The colour is a help, not the
    /// message: write the verdict in the text too.
    pub fn marked(text: impl Into<String>, class: CellClass) -> Self {
        Cell {
            text: text.into(),
            class: Some(class),
        }
    }
}

impl From<&str> for Cell {
    fn from(text: &str) -> Self {
        Cell::new(text)
    }
}

impl From<String> for Cell {
    fn from(text: String) -> Self {
        Cell::new(text)
    }
}

/// A table with a header row.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Table {
    caption: Option<String>,
    header: Vec<String>,
    rows: Vec<Vec<Cell>>,
    sortable: bool,
    /// Columns a reader can filter the rows by.
    filters: Vec<usize>,
}

impl Table {
    /// A table with these column headings.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Table {
            caption: None,
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
            sortable: false,
            filters: Vec::new(),
        }
    }

    /// Sets the caption (shown as "Table n. caption").
    pub fn caption(&mut self, text: impl Into<String>) -> &mut Self {
        self.caption = Some(text.into());
        self
    }

    /// Appends a row, which must have one cell per column.
    pub fn row<C: Into<Cell>>(
        &mut self,
        cells: impl IntoIterator<Item = C>,
    ) -> Result<&mut Self, HtmlError> {
        let row: Vec<Cell> = cells.into_iter().map(Into::into).collect();
        if row.len() != self.header.len() {
            return Err(HtmlError::RowLength {
                expected: self.header.len(),
                actual: row.len(),
            });
        }
        self.rows.push(row);
        Ok(self)
    }

    /// Number of rows (without the header).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Lets a reader sort the rows by any column: a click on a heading sorts by it
    /// (numbers as numbers, the rest as text), a second click reverses the order.
    pub fn sortable(&mut self) -> &mut Self {
        self.sortable = true;
        self
    }

    /// Lets a reader show only the rows with one value of each of these columns (a picker
    /// per column above the table, listing the column's values). Makes the table sortable.
    pub fn filterable(&mut self, columns: &[&str]) -> Result<&mut Self, HtmlError> {
        let found: Vec<usize> = columns
            .iter()
            .map(|name| {
                self.header
                    .iter()
                    .position(|h| h == name)
                    .ok_or_else(|| HtmlError::NoColumn {
                        column: (*name).to_owned(),
                    })
            })
            .collect::<Result<_, _>>()?;
        for i in found {
            if !self.filters.contains(&i) {
                self.filters.push(i);
            }
        }
        self.sortable = true;
        Ok(self)
    }

    /// Whether the table needs [`TABLES_JS`].
    pub(super) fn interactive(&self) -> bool {
        self.sortable || !self.filters.is_empty()
    }
}

/// Adds sorting to every `table.sortable` (a button in each heading) and, above a table
/// with `data-filter` (column indices), a picker per column that hides the other rows.
pub(super) const TABLES_JS: &str = include_str!("tables.js");

pub(super) fn render_table(t: &Table, number: usize, out: &mut String) {
    out.push_str("<table");
    if t.sortable {
        out.push_str(" class=\"sortable\"");
    }
    if !t.filters.is_empty() {
        let cols: Vec<String> = t.filters.iter().map(usize::to_string).collect();
        let _ = write!(out, " data-filter=\"{}\"", cols.join(" "));
    }
    out.push_str(">\n");
    if let Some(c) = &t.caption {
        let _ = writeln!(out, "<caption>Table {number}. {}</caption>", escape(c));
    }
    out.push_str("<thead><tr>");
    for h in &t.header {
        let _ = write!(out, "<th scope=\"col\">{}</th>", escape(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in &t.rows {
        out.push_str("<tr>");
        for c in row {
            match c.class {
                Some(class) => {
                    let _ = write!(
                        out,
                        "<td class=\"{}\">{}</td>",
                        class.css(),
                        escape(&c.text)
                    );
                }
                None => {
                    let _ = write!(out, "<td>{}</td>", escape(&c.text));
                }
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}
