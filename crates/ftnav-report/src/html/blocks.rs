//! What a report is made of: blocks (paragraphs, tables, figures, lists, preformatted
//! text, trusted markup, folded `<details>`), the sections that hold them, and the two
//! columns of the first screen.

use super::common::{check_svg, inline_svg, HtmlError};
use super::table::Table;
use crate::figures::Figure;

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Block {
    Paragraph(String),
    Table(Table),
    Figure {
        svg: String,
        caption: String,
        /// The SVG file's name, for the fallback of a compressed figure.
        file: Option<String>,
    },
    /// Trusted markup made by this crate, added as it is.
    Raw(String),
    Pre(String),
    List(Vec<String>),
    /// A `<details>` element, collapsed: its summary line and its blocks.
    Details {
        summary: String,
        body: Blocks,
    },
}

/// The methods that append blocks, shared by [`Section`] and [`Blocks`] (each has a
/// `push`).
macro_rules! block_methods {
    () => {
        /// Appends a paragraph of plain text.
        pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
            self.push(Block::Paragraph(text.into()))
        }

        /// Appends a table.
        pub fn table(&mut self, table: Table) -> &mut Self {
            self.push(Block::Table(table))
        }

        /// Appends a figure (its SVG inlined) with a caption ("Figure n. caption").
        pub fn figure(&mut self, figure: &Figure, caption: impl Into<String>) -> &mut Self {
            let svg = inline_svg(&figure.svg);
            let file = figure
                .svg_path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned());
            self.push(Block::Figure {
                svg,
                caption: caption.into(),
                file,
            })
        }

        /// Appends an SVG document given as text; it must be one `<svg>…</svg>` element
        /// with no script and no external reference.
        pub fn svg(
            &mut self,
            svg: &str,
            caption: impl Into<String>,
        ) -> Result<&mut Self, HtmlError> {
            check_svg(svg)?;
            Ok(self.push(Block::Figure {
                svg: inline_svg(svg),
                caption: caption.into(),
                file: None,
            }))
        }

        /// Appends markup made by this crate (the replay viewer, links), not escaped.
        pub(crate) fn raw_html(&mut self, html: String) -> &mut Self {
            self.push(Block::Raw(html))
        }

        /// Appends preformatted text (e.g. the command line), shown verbatim.
        pub fn pre(&mut self, text: impl Into<String>) -> &mut Self {
            self.push(Block::Pre(text.into()))
        }

        /// Appends a bulleted list.
        pub fn list<S: Into<String>>(&mut self, items: impl IntoIterator<Item = S>) -> &mut Self {
            self.push(Block::List(items.into_iter().map(Into::into).collect()))
        }

        /// Appends a collapsed `<details>` element whose closed form shows `summary`, and
        /// returns its body. It is not listed in the contents.
        pub fn details(&mut self, summary: impl Into<String>) -> &mut Blocks {
            self.push(Block::Details {
                summary: summary.into(),
                body: Blocks::default(),
            });
            match self.last_block() {
                Some(Block::Details { body, .. }) => body,
                _ => unreachable!("a details block was just appended"),
            }
        }
    };
}

/// Blocks outside a section's own list: the body of a `<details>` element, a column of
/// the first screen. Built with the same methods as a [`Section`].
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Blocks {
    pub(super) blocks: Vec<Block>,
}

impl Blocks {
    fn push(&mut self, b: Block) -> &mut Self {
        self.blocks.push(b);
        self
    }

    fn last_block(&mut self) -> Option<&mut Block> {
        self.blocks.last_mut()
    }

    block_methods!();
}

/// A section: a heading, its blocks, then its subsections.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Section {
    pub(super) heading: String,
    pub(super) blocks: Vec<Block>,
    pub(super) subsections: Vec<Section>,
}

impl Section {
    pub(super) fn new(heading: &str) -> Self {
        Section {
            heading: heading.to_owned(),
            ..Section::default()
        }
    }

    fn push(&mut self, b: Block) -> &mut Self {
        self.blocks.push(b);
        self
    }

    fn last_block(&mut self) -> Option<&mut Block> {
        self.blocks.last_mut()
    }

    block_methods!();

    /// Appends a subsection and returns it.
    pub fn subsection(&mut self, heading: &str) -> &mut Section {
        self.subsections.push(Section::new(heading));
        let last = self.subsections.len() - 1;
        &mut self.subsections[last]
    }
}

/// The first screen of a report, above the contents: a column of text (the answer in
/// words, small tables) beside a column for one figure. Its figures are inlined as
/// markup even when the report compresses figures, so the first screen is whole
/// without script.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Glance {
    pub(super) text: Blocks,
    pub(super) aside: Blocks,
}

impl Glance {
    /// The text column (left).
    pub fn text(&mut self) -> &mut Blocks {
        &mut self.text
    }

    /// The figure column (right).
    pub fn aside(&mut self) -> &mut Blocks {
        &mut self.aside
    }
}
