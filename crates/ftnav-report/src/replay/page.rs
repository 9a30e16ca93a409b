//! The viewer as markup: a standalone page (`ftnav replay`) and a section of the report.

use super::data::ReplayData;
use crate::html::{escape, HtmlReport};

const VIEWER_HTML: &str = include_str!("assets/viewer.html");
const VIEWER_CSS: &str = include_str!("assets/viewer.css");
const VIEWER_JS: &str = include_str!("assets/viewer.js");

/// The replay file as the text of a `<script type="application/json">` element: `<` is
/// written as `\u003c` (it only occurs inside JSON strings), so no `</script>` can end it.
fn json_for_script(data: &ReplayData) -> String {
    data.to_json().replace('<', "\\u003c")
}

/// The viewer: markup, styles, the data and the script, for the body of a page.
pub fn viewer_fragment(data: &ReplayData) -> String {
    format!(
        "<style>{VIEWER_CSS}</style>\n{VIEWER_HTML}<script type=\"application/json\" \
         id=\"ftnav-replay-data\">{}</script>\n<script>\n{VIEWER_JS}</script>\n",
        json_for_script(data)
    )
}

/// A self-contained page with the viewer (inline script and styles, nothing fetched).
pub fn standalone_page(data: &ReplayData, title: &str) -> String {
    let title = escape(title);
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>body{{font-family:system-ui,-apple-system,'Segoe UI',\
         sans-serif;line-height:1.5;color:#222;max-width:1100px;margin:1em auto;padding:0 1em}}\
         </style>\n</head>\n<body>\n<h1>{title}</h1>\n<p>{} recorded episodes in {} \
         (policy, fault) groups.</p>\n{}</body>\n</html>\n",
        data.episode_count(),
        data.groups.len(),
        viewer_fragment(data)
    )
}

/// The heading of the report's replay section (links to it use its anchor).
pub const REPORT_HEADING: &str = "Episode replays";

/// Adds the "Episode replays" section to the report: the recorded test-maze episodes of
/// `test` in `maze`. Adds nothing when no episode was recorded.
pub fn add_report_section(report: &mut HtmlReport, data: &ReplayData) {
    if data.episode_count() == 0 {
        return;
    }
    report.compress_figures();
    let s = report.section(REPORT_HEADING);
    s.paragraph(format!(
        "The first {} recorded episodes of every policy and fault mask in the test maze, move by \
         move (the fault-tolerant policy's three perception moves and its movement each count as a \
         move). Pick a policy, a fault mask and an episode; drag the timeline or play it.",
        data.max_episodes_per_group()
    ));
    s.raw_html(viewer_fragment(data));
}
