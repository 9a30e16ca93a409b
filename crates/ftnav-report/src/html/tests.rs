//! Tests of the HTML report builder.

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
