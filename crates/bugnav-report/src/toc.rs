//! The report's table of contents, built from the finished page: every `<h2>` becomes
//! an entry (headings without an `id` get one from their text) and every `<figure id>`
//! an entry under its section. Reading the page rather than a list kept by hand means a
//! section added anywhere in `report.rs` appears in the contents without further edits.

use std::fmt::Write as _;

/// Where the contents go: `report.rs` writes it once, after the introduction.
pub(crate) const MARK: &str = "<!-- contents -->\n";

/// An id from a heading's text: lower-case letters and digits, runs of others as '-'.
fn slug(text: &str) -> String {
    let mut s = String::new();
    for c in text.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('-') && !s.is_empty() {
            s.push('-');
        }
    }
    format!("section-{}", s.trim_end_matches('-'))
}

/// Text without tags.
fn plain(html: &str) -> String {
    let mut out = String::new();
    let mut in_tag = false;
    for c in html.chars() {
        match c {
            '<' => in_tag = true,
            '>' => in_tag = false,
            _ if !in_tag => out.push(c),
            _ => {}
        }
    }
    out
}

/// A heading's id and title, and its figures' ids and captions.
type Section = (String, String, Vec<(String, String)>);

/// `html` with ids on its `<h2>`s and the contents at [`MARK`] (unchanged if the mark is
/// missing).
pub(crate) fn with_contents(html: &str) -> String {
    let Some(mark) = html.find(MARK) else {
        return html.to_string();
    };
    let (head, body) = html.split_at(mark + MARK.len());
    let mut page = String::new();
    let mut sections: Vec<Section> = Vec::new();
    let mut rest = body;
    while let Some(at) = rest.find(['<']) {
        page.push_str(&rest[..at]);
        rest = &rest[at..];
        if rest.starts_with("<h2") {
            let open_end = rest.find('>').map_or(rest.len(), |k| k + 1);
            let close = rest.find("</h2>").unwrap_or(rest.len());
            let open = &rest[..open_end];
            let inner = &rest[open_end.min(close)..close];
            let title = plain(inner);
            let id = match open.split_once("id=\"") {
                Some((_, v)) => v.split('"').next().unwrap_or_default().to_string(),
                None => slug(&title),
            };
            if open.contains("id=\"") {
                page.push_str(open);
            } else {
                let _ = write!(page, "<h2 id=\"{id}\"{}", &open[3..]);
            }
            sections.push((id, title, Vec::new()));
            rest = &rest[open_end..];
        } else if rest.starts_with("<figure id=\"") {
            let id = rest[12..].split('"').next().unwrap_or_default().to_string();
            let end = rest.find("</figure>").unwrap_or(rest.len());
            let fig = &rest[..end];
            let hidden = fig[..fig.find('>').unwrap_or(0)].contains("length-successes");
            if let Some(k) = fig.find("<figcaption>")
                && !hidden
                && let Some(s) = sections.last_mut()
            {
                let cap = &fig[k + 12..];
                let cap = cap.split(" (<a href").next().unwrap_or(cap);
                s.2.push((id, plain(cap)));
            }
            page.push_str(&rest[..1]);
            rest = &rest[1..];
        } else {
            page.push_str(&rest[..1]);
            rest = &rest[1..];
        }
    }
    page.push_str(rest);
    let mut toc = String::from("<nav id=\"contents\"><h2>Contents</h2>\n<ol>\n");
    for (id, title, figures) in &sections {
        let _ = write!(toc, "<li><a href=\"#{id}\">{title}</a>");
        if !figures.is_empty() {
            toc.push_str("\n<ol>\n");
            for (f, cap) in figures {
                let _ = writeln!(toc, "<li><a href=\"#{f}\">{cap}</a></li>");
            }
            toc.push_str("</ol>\n");
        }
        toc.push_str("</li>\n");
    }
    toc.push_str("</ol></nav>\n");
    format!("{}{toc}{page}", &head[..mark])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_section_and_figure_is_listed_and_linked() {
        let html = format!(
            "<h1>r</h1>{MARK}<h2 id=\"figures\">Figures</h2><figure id=\"a.svg\" class=\"other\"><svg></svg><figcaption>A &amp; b (<a href=\"figures/a.svg\">a.svg</a>)</figcaption></figure><figure id=\"b.svg\" class=\"length-successes\"><figcaption>B</figcaption></figure><h2>Pooled statistics</h2><p>x</p>"
        );
        let out = with_contents(&html);
        assert!(out.starts_with("<h1>r</h1><nav id=\"contents\">"), "{out}");
        assert!(out.contains("<li><a href=\"#figures\">Figures</a>"));
        assert!(out.contains("<li><a href=\"#a.svg\">A &amp; b</a></li>"));
        assert!(!out.contains("#b.svg"));
        assert!(out.contains("<a href=\"#section-pooled-statistics\">Pooled statistics</a>"));
        assert!(out.contains("<h2 id=\"section-pooled-statistics\">Pooled statistics</h2>"));
        assert!(!out.contains(MARK));
    }
}
