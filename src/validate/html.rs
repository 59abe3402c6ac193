//! `report.html`: the report as one self-contained page, written from the
//! same records as `report.md` (its sections rendered by pulldown-cmark): the
//! plots inlined as SVG, a contents list, the findings first, the verdict
//! table sortable and filterable by verdict, each scenario folded. No
//! network fetch; the page's script is its own few lines.

use super::findings::{self, Findings};
use super::report::{anchor, header, scenario_body, verdict_rows, VerdictRow};
use super::JobRecord;
use crate::error::Error;
use pulldown_cmark::{Event, HeadingLevel, Options, Parser, Tag, TagEnd};
use std::fmt::Write as _;
use std::path::Path;

/// The largest plot inlined \[bytes\]; a larger one is linked instead.
const MAX_PLOT_BYTES: u64 = 16 << 20;

/// The page's style.
const STYLE: &str = include_str!("html/report.css");
/// The page's script: sorting and filtering the verdict table, opening the
/// scenario a link points into.
const SCRIPT: &str = include_str!("html/report.js");

/// The whole page; `plot_dir` holds the plots the records name.
pub fn page(
    records: &[JobRecord],
    findings: &Findings,
    wall: f64,
    banner: &str,
    plot_dir: &Path,
) -> Result<String, Error> {
    let mut contents = Vec::new();
    let mut body = String::new();
    body.push_str(&render(
        &(banner.to_string() + &header(records, wall)),
        &mut contents,
    ));
    body.push_str(&render(&findings::markdown(findings), &mut contents));
    contents.push((2, "verdicts".to_string(), "Verdicts".to_string()));
    verdict_table(&mut body, &verdict_rows(records));
    contents.push((2, "scenarios".to_string(), "Scenarios".to_string()));
    let _ = writeln!(body, "<h2 id=\"scenarios\">Scenarios</h2>");
    for r in records {
        scenario(&mut body, r, &mut contents);
    }
    let body = inline_plots(&body, plot_dir)?;
    let mut html = String::with_capacity(body.len() + 8192);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>monodrive validation report</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n<nav id=\"contents\">\n<h2>Contents</h2>\n{}</nav>\n<main>\n{body}</main>\n<script>\n{SCRIPT}</script>\n</body>\n</html>\n",
        contents_list(&contents)
    );
    Ok(html)
}

/// `md` as HTML, each h2 and h3 given the anchor GitHub would give it and
/// listed in `contents` as (level, id, text).
fn render(md: &str, contents: &mut Vec<(u8, String, String)>) -> String {
    let mut events: Vec<Event> = Parser::new_ext(md, Options::ENABLE_TABLES).collect();
    let mut i = 0;
    while i < events.len() {
        if let Event::Start(Tag::Heading { level, .. }) = &events[i] {
            let level = *level;
            let end = (i..events.len())
                .find(|&k| matches!(events[k], Event::End(TagEnd::Heading(_))))
                .unwrap_or(events.len());
            let text: String = events[i..end]
                .iter()
                .filter_map(|e| match e {
                    Event::Text(t) | Event::Code(t) => Some(t.as_ref()),
                    _ => None,
                })
                .collect();
            let id = anchor(&text);
            if let Some(depth) = match level {
                HeadingLevel::H2 => Some(2),
                HeadingLevel::H3 => Some(3),
                _ => None,
            } {
                contents.push((depth, id.clone(), text));
            }
            events[i] = Event::Start(Tag::Heading {
                level,
                id: Some(id.into()),
                classes: Vec::new(),
                attrs: Vec::new(),
            });
            i = end;
        }
        i += 1;
    }
    let mut html = String::new();
    pulldown_cmark::html::push_html(&mut html, events.into_iter());
    html
}

/// The contents list: each h2, its h3s nested below it.
fn contents_list(contents: &[(u8, String, String)]) -> String {
    let mut html = String::from("<ul>\n");
    let mut nested = false;
    for (i, (level, id, text)) in contents.iter().enumerate() {
        if *level == 2 && nested {
            html.push_str("</ul>\n");
            nested = false;
        }
        if *level == 2 && i > 0 {
            html.push_str("</li>\n");
        }
        if *level == 3 && !nested {
            html.push_str("<ul>\n");
            nested = true;
        }
        let _ = write!(html, "<li><a href=\"#{id}\">{}</a>", escape(text));
        if *level == 3 {
            html.push_str("</li>\n");
        }
    }
    if nested {
        html.push_str("</ul>\n");
    }
    if !contents.is_empty() {
        html.push_str("</li>\n");
    }
    html.push_str("</ul>\n");
    html
}

/// The verdict table, each row tagged with its verdict and whether it is as
/// expected, above the filter buttons the script wires.
fn verdict_table(html: &mut String, rows: &[VerdictRow]) {
    let _ = writeln!(html, "<h2 id=\"verdicts\">Verdicts</h2>");
    let _ = writeln!(
        html,
        "<p class=\"filters\">Show: <button data-filter=\"all\" class=\"on\">all</button> <button data-filter=\"unexpected\">not as expected</button> <button data-filter=\"PASS\">PASS</button> <button data-filter=\"FAIL\">FAIL</button> <button data-filter=\"INCONCLUSIVE\">INCONCLUSIVE</button> <button data-filter=\"ERROR\">ERROR</button> <span id=\"shown\"></span></p>"
    );
    let _ = writeln!(html, "<table id=\"verdict-table\">\n<thead><tr><th>scenario</th><th>model</th><th>against</th><th>verdict</th><th>metrics beyond bound</th></tr></thead>\n<tbody>");
    for r in rows {
        let class = if r.expected {
            ""
        } else {
            " class=\"unexpected\""
        };
        let detail = r.error.as_deref().unwrap_or(&r.beyond);
        let _ = writeln!(
            html,
            "<tr data-verdict=\"{}\" data-expected=\"{}\"{class}><td><a href=\"#{}\">{}</a></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            r.verdict,
            r.expected,
            anchor(&r.scenario),
            escape(&r.scenario),
            escape(&r.model),
            escape(&r.against),
            escape(&r.reading),
            escape(detail)
        );
    }
    let _ = writeln!(html, "</tbody>\n</table>");
}

/// A scenario run's section, folded under its name and verdicts.
fn scenario(html: &mut String, r: &JobRecord, contents: &mut Vec<(u8, String, String)>) {
    let id = anchor(&r.report.name);
    contents.push((3, id.clone(), r.report.name.clone()));
    let unexpected = r
        .report
        .judgements
        .iter()
        .any(|j| !j.verdict.is_expected(j.expected))
        || r.report.error.is_some();
    let verdicts: Vec<&str> = r
        .report
        .judgements
        .iter()
        .map(|j| j.verdict.as_str())
        .collect();
    let mark = if unexpected {
        " ⚠ not as expected"
    } else {
        ""
    };
    let mut md = String::new();
    scenario_body(&mut md, r);
    let _ = writeln!(
        html,
        "<details id=\"{id}\" class=\"scenario\"><summary><h3>{}</h3> <span class=\"verdicts\">{}{mark}</span></summary>\n{}</details>",
        escape(&r.report.name),
        verdicts.join(", "),
        render(&md, &mut Vec::new())
    );
}

/// `html` with each `<img src="plots/NAME">` replaced by that plot's SVG.
fn inline_plots(html: &str, plot_dir: &Path) -> Result<String, Error> {
    const OPEN: &str = "<img src=\"plots/";
    let mut out = String::with_capacity(html.len());
    let mut rest = html;
    while let Some(at) = rest.find(OPEN) {
        out.push_str(&rest[..at]);
        let tail = &rest[at + OPEN.len()..];
        let name_end = tail.find('"').unwrap_or(tail.len());
        let name = &tail[..name_end];
        let tag_end = tail.find('>').map_or(tail.len(), |k| k + 1);
        out.push_str(&plot_svg(plot_dir, name)?);
        rest = &tail[tag_end..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The plot `name` as an inline `<svg>` in a figure (its XML declaration
/// dropped), or a link to it when it is too large or not a plain file name.
fn plot_svg(plot_dir: &Path, name: &str) -> Result<String, Error> {
    let plain = !name.is_empty() && name.ends_with(".svg") && !name.contains(['/', '\\']);
    let path = plot_dir.join(name);
    let text = match plain {
        true => crate::input::read_text_capped(&path, MAX_PLOT_BYTES),
        false => Err(std::io::Error::other("not a plot name")),
    };
    let svg = match text {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Error::io(&path, e)),
        Err(_) => return Ok(format!("<a href=\"plots/{0}\">{0}</a>", escape(name))),
    };
    let start = svg.find("<svg").unwrap_or(0);
    Ok(format!(
        "<figure class=\"plot\" title=\"{}\">{}</figure>",
        escape(name),
        &svg[start..]
    ))
}

/// `text` safe inside HTML text and attribute values.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}
