//! Tests of the HTML report builder.

use super::common::inline_svg;
use super::*;

fn sample() -> HtmlReport {
    let mut r = HtmlReport::new("ftnav <report> & \"more\" 'x'");
    r.paragraph("Intro: a < b & c > d");
    let mut t = Table::new(["claim", "verdict"]);
    t.caption("Claims & checks");
    t.row([
        Cell::new("simple survives <60 steps>"),
        Cell::marked("yes", CellClass::Reproduced),
    ])
    .unwrap();
    t.row([
        Cell::from("front dead"),
        Cell::marked("no", CellClass::NotReproduced),
    ])
    .unwrap();
    t.row(["n", "7"]).unwrap();
    let svg = "<svg width=\"10\" height=\"10\" viewBox=\"0 0 10 10\" \
               xmlns=\"http://www.w3.org/2000/svg\"><rect width=\"5\" height=\"5\"/></svg>";
    let s = r.section("Results");
    s.paragraph("Numbers.").table(t);
    s.svg(svg, "A square 'figure'").unwrap();
    s.subsection("Results")
        .pre("ftnav eval --policy <p> && echo")
        .list(["one", "t<w>o"]);
    r.section("Results").paragraph("Same heading again.");
    r.section("Ünïcode & signs").paragraph("x");
    r
}

#[test]
fn escapes_the_five_characters() {
    assert_eq!(
        escape("<a href='x'>&\"</a>"),
        "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;"
    );
    let html = sample().render();
    assert!(html.contains("<title>ftnav &lt;report&gt; &amp; &quot;more&quot; &#39;x&#39;</title>"));
    assert!(html.contains("<p>Intro: a &lt; b &amp; c &gt; d</p>"));
    assert!(html.contains("<pre>ftnav eval --policy &lt;p&gt; &amp;&amp; echo</pre>"));
    assert!(html.contains("<li>t&lt;w&gt;o</li>"));
}

#[test]
fn contains_every_section_table_and_figure() {
    let html = sample().render();
    for (id, h) in [
        ("results", 2),
        ("results-2", 3),
        ("results-3", 2),
        ("ünïcode-signs", 2),
    ] {
        assert!(html.contains(&format!("<h{h} id=\"{id}\">")), "{id}");
        assert!(html.contains(&format!("<a href=\"#{id}\">")), "toc {id}");
    }
    assert!(html.contains("<caption>Table 1. Claims &amp; checks</caption>"));
    assert!(html.contains("<td class=\"reproduced\">yes</td>"));
    assert!(html.contains("<td class=\"not-reproduced\">no</td>"));
    assert!(html.contains("<strong>Figure 1.</strong> A square &#39;figure&#39;"));
    assert!(html.contains("<rect width=\"5\" height=\"5\"/>"));
    assert_eq!(html.matches("<section>").count(), 4);
    assert_eq!(html.matches("</section>").count(), 4);
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
}

#[test]
fn is_self_contained() {
    let html = sample().render();
    assert!(!html.contains("http://") && !html.contains("https://"));
    assert!(!html.contains("<script") && !html.contains("<link") && !html.contains("src="));
}

#[test]
fn refuses_bad_rows_and_unsafe_svg() {
    let mut t = Table::new(["a", "b"]);
    assert!(matches!(
        t.row(["1"]),
        Err(HtmlError::RowLength {
            expected: 2,
            actual: 1
        })
    ));
    assert!(t.is_empty());
    let mut r = HtmlReport::new("t");
    let s = r.section("s");
    for bad in [
        "<div></div>",
        "<svg><rect/>",
        "<svg><script>alert(1)</script></svg>",
        "<svg><image href=\"https://example.invalid/x.png\"/></svg>",
        "<svg><foreignObject></foreignObject></svg>",
    ] {
        assert!(
            matches!(s.svg(bad, "c"), Err(HtmlError::BadSvg { .. })),
            "{bad}"
        );
    }
    assert!(s.svg("<?xml version=\"1.0\"?>\n<svg></svg>", "c").is_err());
    assert_eq!(
        inline_svg("<?xml version=\"1.0\"?>\n<svg></svg>"),
        "<svg></svg>"
    );
}

#[test]
fn slugs_are_plain() {
    assert_eq!(
        slug("Fault tolerance: front sensor dead!"),
        "fault-tolerance-front-sensor-dead"
    );
    assert_eq!(slug("***"), "section");
}

#[test]
fn writes_atomically_into_a_new_folder() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out/report.html");
    let r = sample();
    r.write(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), r.render());
    assert_eq!(
        std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
        1
    );
}

#[test]
fn a_sortable_filterable_table_carries_its_script_and_a_plain_one_none() {
    let mut r = HtmlReport::new("t");
    let mut t = Table::new(["policy", "fault", "survival"]);
    t.row(["simple", "none", "84%"]).unwrap();
    assert!(matches!(
        t.filterable(&["policy", "speed"]),
        Err(HtmlError::NoColumn { column }) if column == "speed"
    ));
    t.filterable(&["fault", "policy"]).unwrap();
    r.section("Results").table(t);
    let html = r.render();
    assert!(
        html.contains("<table class=\"sortable\" data-filter=\"1 0\">"),
        "{html}"
    );
    assert_eq!(html.matches("<script>").count(), 1);
    assert!(html.contains("table.sortable"));
    // Without script the rows are all there as plain markup.
    assert!(html.contains("<tr><td>simple</td><td>none</td><td>84%</td></tr>"));

    let mut plain = HtmlReport::new("t");
    let mut t = Table::new(["a"]);
    t.row(["1"]).unwrap();
    plain.section("s").table(t);
    assert!(!plain.render().contains("<script"));
}

#[test]
fn details_fold_their_blocks_and_stay_out_of_the_contents() {
    let mut r = HtmlReport::new("t");
    let s = r.section("Per policy");
    s.details("simple — front: 31% survive")
        .paragraph("inside")
        .list(["a"]);
    s.details("second").pre("x");
    let html = r.render();
    assert!(
        html.contains("<details>\n<summary>simple — front: 31% survive</summary>\n<p>inside</p>")
    );
    assert_eq!(html.matches("<details>").count(), 2);
    assert_eq!(html.matches("</details>").count(), 2);
    assert!(!html.contains("href=\"#simple"));
    assert!(html.contains("<a href=\"#per-policy\">"));
}

#[test]
fn the_glance_comes_first_with_its_figures_uncompressed() {
    let mut r = HtmlReport::new("t");
    r.compress_figures();
    r.paragraph("intro");
    let svg = "<svg width=\"10\" height=\"10\"><rect width=\"5\" height=\"5\"/></svg>";
    r.section("Later").svg(svg, "compressed").unwrap();
    let g = r.glance();
    g.text().paragraph("The answer.");
    g.aside().svg(svg, "at a glance").unwrap();
    let html = r.render();
    let glance = html.find("<header class=\"glance\">").unwrap();
    assert!(glance < html.find("<p>intro</p>").unwrap());
    assert!(glance < html.find("<nav>").unwrap());
    let aside = html.find("<div class=\"glance-aside\">").unwrap();
    assert!(html[aside..].starts_with(&format!("<div class=\"glance-aside\">\n<figure>\n{svg}")));
    // The later figure is compressed; the glance's is numbered first.
    assert_eq!(html.matches("data-svgz=").count(), 1);
    assert!(html.contains("<strong>Figure 1.</strong> at a glance"));
    assert_eq!(anchor("Episode replays"), "episode-replays");
}
