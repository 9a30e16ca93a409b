//! Episode replays: the recorded moves of evaluation episodes (`replay.json`, written by
//! `ftnav eval` and `ftnav reproduce`) and the interactive viewer that plays them back,
//! embedded in `report.html` or written on its own by `ftnav replay`.
//!
//! | file | what it holds |
//! |---|---|
//! | `data.rs` | [`ReplayData`], the file's model; building it from evaluation results |
//! | `error.rs` | [`ReplayError`] |
//! | `codec.rs` | one episode as quantised, delta-coded columns, gzip-compressed, base64 |
//! | `page.rs` | the viewer: the standalone page and the report section |
//! | `assets/` | the viewer's script, styles and markup (inlined at build time) |

mod codec;
mod data;
mod error;
mod page;

pub use codec::{decode_episode, encode_episode, DecodedEpisode, DecodedMove};
pub use data::*;
pub use error::ReplayError;
pub use page::{add_report_section, standalone_page, REPORT_HEADING};

#[cfg(test)]
mod tests;
