//! Our own SVG as PDF, without dependencies.
//!
//! Every SVG bugnav writes is hand-written from a few primitives (`rect`, `line`,
//! `polyline`, `polygon`, `circle`, `path` with M/L/H/V/Z, `text`, `g` with
//! `translate`/`rotate`), so this converter handles exactly those and refuses anything
//! else, rather than pulling in a general SVG renderer and a font database (whose
//! output would depend on the fonts of the machine). Text stays text: it is set in
//! the base-14 Helvetica with WinAnsi encoding, which every PDF reader has, so nothing
//! is embedded, the file is a few kB, and `pdftotext` extracts captions and labels.
//! `text-anchor` uses Helvetica's published advance widths. Output is deterministic:
//! no dates, no IDs, uncompressed streams.

use std::collections::BTreeMap;
use std::fmt::Write;

use thiserror::Error;

/// Why an SVG could not be converted.
#[derive(Debug, Error, PartialEq)]
#[error("SVG to PDF: {0}")]
pub struct PdfError(pub String);

/// An affine transform `[a b c d e f]` (PDF order).
#[derive(Clone, Copy, Debug, PartialEq)]
struct M([f64; 6]);

impl M {
    const ID: M = M([1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    /// `self` applied after `inner` (first `inner`, then `self`).
    fn then_inner(&self, inner: &M) -> M {
        let [a, b, c, d, e, f] = self.0;
        let [a2, b2, c2, d2, e2, f2] = inner.0;
        M([
            a * a2 + c * b2,
            b * a2 + d * b2,
            a * c2 + c * d2,
            b * c2 + d * d2,
            a * e2 + c * f2 + e,
            b * e2 + d * f2 + f,
        ])
    }
    fn translate(x: f64, y: f64) -> M {
        M([1.0, 0.0, 0.0, 1.0, x, y])
    }
}

/// Inherited presentation attributes.
#[derive(Clone, Debug)]
struct Style {
    fill: Option<[f64; 3]>,
    stroke: Option<[f64; 3]>,
    stroke_width: f64,
    dash: Option<Vec<f64>>,
    fill_opacity: f64,
    font_size: f64,
    anchor: String,
    ctm: M,
}

/// One tag of our SVG.
#[derive(Debug)]
struct Tag {
    name: String,
    attrs: BTreeMap<String, String>,
    closing: bool,
    empty: bool,
}

fn unescape(t: &str) -> String {
    t.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// Splits the document into tags and text (our SVG has no comments, CDATA or
/// processing instructions).
fn tokens(svg: &str) -> Result<Vec<Result<Tag, String>>, PdfError> {
    let mut out = Vec::new();
    let mut rest = svg;
    while !rest.is_empty() {
        if let Some(body) = rest.strip_prefix('<') {
            let end = body
                .find('>')
                .ok_or_else(|| PdfError("unterminated tag".into()))?;
            let inner = &body[..end];
            rest = &body[end + 1..];
            let closing = inner.starts_with('/');
            let empty = inner.ends_with('/');
            let inner = inner.trim_start_matches('/').trim_end_matches('/');
            let name_end = inner
                .find(|c: char| c.is_whitespace())
                .unwrap_or(inner.len());
            let name = inner[..name_end].to_string();
            let mut attrs = BTreeMap::new();
            let mut a = inner[name_end..].trim_start();
            while !a.is_empty() {
                let eq = a
                    .find('=')
                    .ok_or_else(|| PdfError(format!("<{name}>: attribute without value")))?;
                let key = a[..eq].trim().to_string();
                let v = &a[eq + 1..];
                let q = v.chars().next().unwrap_or('"');
                let v = &v[1..];
                let close = v
                    .find(q)
                    .ok_or_else(|| PdfError(format!("<{name}>: unterminated attribute")))?;
                attrs.insert(key, unescape(&v[..close]));
                a = v[close + 1..].trim_start();
            }
            out.push(Ok(Tag {
                name,
                attrs,
                closing,
                empty,
            }));
        } else {
            let end = rest.find('<').unwrap_or(rest.len());
            out.push(Err(unescape(&rest[..end])));
            rest = &rest[end..];
        }
    }
    Ok(out)
}

fn colour(v: &str) -> Result<Option<[f64; 3]>, PdfError> {
    let hex = |s: &str| u8::from_str_radix(s, 16).map(|x| x as f64 / 255.0);
    let bad = || PdfError(format!("unsupported colour {v:?}"));
    Ok(match v {
        "none" => None,
        "black" => Some([0.0; 3]),
        "white" => Some([1.0; 3]),
        _ if v.starts_with('#') && v.len() == 7 => Some([
            hex(&v[1..3]).map_err(|_| bad())?,
            hex(&v[3..5]).map_err(|_| bad())?,
            hex(&v[5..7]).map_err(|_| bad())?,
        ]),
        _ if v.starts_with('#') && v.len() == 4 => {
            let d = |k: usize| hex(&v[k..k + 1].repeat(2));
            Some([
                d(1).map_err(|_| bad())?,
                d(2).map_err(|_| bad())?,
                d(3).map_err(|_| bad())?,
            ])
        }
        _ => return Err(bad()),
    })
}

fn numbers(v: &str) -> Result<Vec<f64>, PdfError> {
    v.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| PdfError(format!("not a number: {t:?}")))
        })
        .collect()
}

fn transform(v: &str) -> Result<M, PdfError> {
    let mut m = M::ID;
    for part in v.split(')').map(str::trim).filter(|p| !p.is_empty()) {
        let (op, args) = part
            .split_once('(')
            .ok_or_else(|| PdfError(format!("transform {v:?}")))?;
        let n = numbers(args)?;
        let t = match (op.trim(), n.as_slice()) {
            ("translate", [x]) => M::translate(*x, 0.0),
            ("translate", [x, y]) => M::translate(*x, *y),
            ("rotate", [deg]) => {
                let (s, c) = deg.to_radians().sin_cos();
                M([c, s, -s, c, 0.0, 0.0])
            }
            ("scale", [k]) => M([*k, 0.0, 0.0, *k, 0.0, 0.0]),
            _ => return Err(PdfError(format!("unsupported transform {v:?}"))),
        };
        m = m.then_inner(&t);
    }
    Ok(m)
}

/// Helvetica advance widths (1/1000 em) of WinAnsi 32..=126, from the base-14 AFM.
const HELVETICA: [u16; 95] = [
    278, 278, 355, 556, 556, 889, 667, 191, 333, 333, 389, 584, 278, 333, 278, 278, 556, 556, 556,
    556, 556, 556, 556, 556, 556, 556, 278, 278, 584, 584, 584, 556, 1015, 667, 667, 722, 722, 667,
    611, 778, 722, 278, 500, 667, 556, 833, 722, 778, 667, 778, 722, 667, 611, 722, 667, 944, 667,
    667, 611, 278, 278, 278, 469, 556, 333, 556, 556, 500, 556, 556, 278, 556, 556, 222, 222, 500,
    222, 833, 556, 556, 556, 556, 333, 500, 278, 556, 500, 722, 500, 500, 500, 334, 260, 334, 584,
];

/// A character as one WinAnsi byte ('?' for what WinAnsi lacks).
fn win_ansi(c: char) -> u8 {
    match c {
        ' '..='~' => c as u8,
        '\u{a0}'..='\u{ff}' => c as u32 as u8,
        '\u{2013}' => 0x96,
        '\u{2014}' => 0x97,
        '\u{2018}' => 0x91,
        '\u{2019}' => 0x92,
        '\u{201c}' => 0x93,
        '\u{201d}' => 0x94,
        '\u{2022}' => 0x95,
        '\u{2026}' => 0x85,
        '\u{20ac}' => 0x80,
        _ => b'?',
    }
}

fn text_width(bytes: &[u8], size: f64) -> f64 {
    bytes
        .iter()
        .map(|b| match b {
            32..=126 => HELVETICA[(b - 32) as usize] as f64,
            _ => 556.0,
        })
        .sum::<f64>()
        * size
        / 1000.0
}

fn pdf_string(bytes: &[u8]) -> String {
    let mut s = String::from("(");
    for &b in bytes {
        match b {
            b'(' | b')' | b'\\' => {
                s.push('\\');
                s.push(b as char);
            }
            32..=126 => s.push(b as char),
            _ => {
                let _ = write!(s, "\\{b:03o}");
            }
        }
    }
    s + ")"
}

fn g(x: f64) -> String {
    let r = format!("{x:.3}");
    let r = r.trim_end_matches('0').trim_end_matches('.');
    if r == "-0" { "0".into() } else { r.into() }
}

/// A circle as four Bézier arcs.
fn circle(c: &mut String, cx: f64, cy: f64, r: f64) {
    let k = 0.552_284_75 * r;
    let _ = writeln!(
        c,
        "{} {} m {} {} {} {} {} {} c {} {} {} {} {} {} c {} {} {} {} {} {} c {} {} {} {} {} {} c h",
        g(cx + r),
        g(cy),
        g(cx + r),
        g(cy + k),
        g(cx + k),
        g(cy + r),
        g(cx),
        g(cy + r),
        g(cx - k),
        g(cy + r),
        g(cx - r),
        g(cy + k),
        g(cx - r),
        g(cy),
        g(cx - r),
        g(cy - k),
        g(cx - k),
        g(cy - r),
        g(cx),
        g(cy - r),
        g(cx + k),
        g(cy - r),
        g(cx + r),
        g(cy - k),
        g(cx + r),
        g(cy)
    );
}

/// Path data with M, L, H, V, Z (absolute and relative).
fn path_data(c: &mut String, d: &str) -> Result<(), PdfError> {
    let mut toks: Vec<String> = Vec::new();
    let mut cur = String::new();
    for ch in d.chars() {
        if ch.is_ascii_alphabetic() {
            if !cur.is_empty() {
                toks.push(std::mem::take(&mut cur));
            }
            toks.push(ch.to_string());
        } else if ch == ',' || ch.is_whitespace() {
            if !cur.is_empty() {
                toks.push(std::mem::take(&mut cur));
            }
        } else if ch == '-' && !cur.is_empty() && !cur.ends_with('e') {
            toks.push(std::mem::take(&mut cur));
            cur.push(ch);
        } else {
            cur.push(ch);
        }
    }
    if !cur.is_empty() {
        toks.push(cur);
    }
    let (mut x, mut y, mut sx, mut sy) = (0.0, 0.0, 0.0, 0.0);
    let mut cmd = 'M';
    let mut k = 0;
    let num = |k: &mut usize| -> Result<f64, PdfError> {
        let t = toks
            .get(*k)
            .ok_or_else(|| PdfError(format!("path {d:?}: missing number")))?;
        *k += 1;
        t.parse()
            .map_err(|_| PdfError(format!("path {d:?}: bad number {t:?}")))
    };
    while k < toks.len() {
        if let Some(ch) = toks[k].chars().next().filter(|c| c.is_ascii_alphabetic()) {
            cmd = ch;
            k += 1;
            if matches!(cmd, 'Z' | 'z') {
                c.push_str("h\n");
                (x, y) = (sx, sy);
                continue;
            }
        }
        let rel = cmd.is_ascii_lowercase();
        let (bx, by) = if rel { (x, y) } else { (0.0, 0.0) };
        match cmd.to_ascii_uppercase() {
            'M' => {
                x = bx + num(&mut k)?;
                y = by + num(&mut k)?;
                (sx, sy) = (x, y);
                let _ = writeln!(c, "{} {} m", g(x), g(y));
                cmd = if rel { 'l' } else { 'L' };
            }
            'L' => {
                x = bx + num(&mut k)?;
                y = by + num(&mut k)?;
                let _ = writeln!(c, "{} {} l", g(x), g(y));
            }
            'H' => {
                x = bx + num(&mut k)?;
                let _ = writeln!(c, "{} {} l", g(x), g(y));
            }
            'V' => {
                y = by + num(&mut k)?;
                let _ = writeln!(c, "{} {} l", g(x), g(y));
            }
            other => return Err(PdfError(format!("path command {other} unsupported"))),
        }
    }
    Ok(())
}

/// Paints the current path with the style.
fn paint(c: &mut String, st: &Style, closed_fill: bool) {
    let fill = if closed_fill { st.fill } else { None };
    let op = match (fill.is_some(), st.stroke.is_some()) {
        (true, true) => "B",
        (true, false) => "f",
        (false, true) => "S",
        (false, false) => "n",
    };
    c.push_str(op);
    c.push('\n');
}

fn set_style(c: &mut String, st: &Style) {
    if let Some([r, gg, b]) = st.fill {
        // Opacity is flattened onto the white page: enough for our light box fills.
        let o = st.fill_opacity;
        let mix = |v: f64| v * o + (1.0 - o);
        let _ = writeln!(c, "{} {} {} rg", g(mix(r)), g(mix(gg)), g(mix(b)));
    }
    if let Some([r, gg, b]) = st.stroke {
        let _ = writeln!(c, "{} {} {} RG", g(r), g(gg), g(b));
    }
    let _ = writeln!(c, "{} w", g(st.stroke_width));
    match &st.dash {
        Some(d) => {
            let v: Vec<String> = d.iter().map(|x| g(*x)).collect();
            let _ = writeln!(c, "[{}] 0 d", v.join(" "));
        }
        None => c.push_str("[] 0 d\n"),
    }
}

/// The PDF of one of our SVG documents: one page the size of the SVG (1 px = 1 pt).
pub fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, PdfError> {
    let toks = tokens(svg)?;
    let mut stack: Vec<(String, Style)> = Vec::new();
    let mut content = String::new();
    let (mut w, mut h) = (0.0, 0.0);
    let mut pending_text: Option<(f64, f64, Style)> = None;
    let mut in_title = 0usize;
    for t in toks {
        let tag = match t {
            Err(text) => {
                if let Some((x, y, st)) = pending_text.as_ref()
                    && in_title == 0
                    && !text.trim().is_empty()
                {
                    text_op(&mut content, &text, *x, *y, st, h);
                }
                continue;
            }
            Ok(tag) => tag,
        };
        if tag.closing {
            match stack.pop() {
                Some((name, _)) if name == tag.name => {}
                _ => return Err(PdfError(format!("unbalanced </{}>", tag.name))),
            }
            match tag.name.as_str() {
                "title" => in_title -= 1,
                "text" => pending_text = None,
                _ => {}
            }
            continue;
        }
        let parent = stack.last().map(|(_, s)| s.clone());
        let mut st = parent.clone().unwrap_or(Style {
            fill: Some([0.0; 3]),
            stroke: None,
            stroke_width: 1.0,
            dash: None,
            fill_opacity: 1.0,
            font_size: 16.0,
            anchor: "start".into(),
            ctm: M::ID,
        });
        let a = &tag.attrs;
        let num = |k: &str, rel: f64| -> Result<f64, PdfError> {
            match a.get(k) {
                None => Ok(0.0),
                Some(v) if v.ends_with('%') => Ok(v[..v.len() - 1]
                    .parse::<f64>()
                    .map_err(|_| PdfError(format!("{k}={v:?}")))?
                    / 100.0
                    * rel),
                Some(v) => v.parse().map_err(|_| PdfError(format!("{k}={v:?}"))),
            }
        };
        if let Some(v) = a.get("fill") {
            st.fill = colour(v)?;
        }
        if let Some(v) = a.get("stroke") {
            st.stroke = colour(v)?;
        }
        if a.contains_key("stroke-width") {
            st.stroke_width = num("stroke-width", 0.0)?;
        }
        if a.contains_key("fill-opacity") {
            st.fill_opacity = num("fill-opacity", 0.0)?;
        }
        if a.contains_key("font-size") {
            st.font_size = num("font-size", 0.0)?;
        }
        if let Some(v) = a.get("text-anchor") {
            st.anchor = v.clone();
        }
        if let Some(v) = a.get("stroke-dasharray") {
            st.dash = Some(numbers(v)?);
        }
        if let Some(v) = a.get("transform") {
            st.ctm = st.ctm.then_inner(&transform(v)?);
        }
        let geometry = |content: &mut String, st: &Style| {
            let [a0, b0, c0, d0, e0, f0] = st.ctm.0;
            // y flips: SVG y down, PDF y up; the page is h high.
            let m = M([1.0, 0.0, 0.0, -1.0, 0.0, h]).then_inner(&M([a0, b0, c0, d0, e0, f0]));
            let _ = writeln!(
                content,
                "q {} {} {} {} {} {} cm",
                g(m.0[0]),
                g(m.0[1]),
                g(m.0[2]),
                g(m.0[3]),
                g(m.0[4]),
                g(m.0[5])
            );
            set_style(content, st);
        };
        match tag.name.as_str() {
            "svg" => {
                let vb = a.get("viewBox").map(|v| numbers(v)).transpose()?;
                match vb.as_deref() {
                    Some([0.0, 0.0, vw, vh]) => (w, h) = (*vw, *vh),
                    _ => (w, h) = (num("width", 0.0)?, num("height", 0.0)?),
                }
                if !(w > 0.0 && h > 0.0) {
                    return Err(PdfError("the <svg> has no size".into()));
                }
                if let Some(v) = a.get("font-size") {
                    st.font_size = v.parse().unwrap_or(16.0);
                }
            }
            "g" | "title" => {}
            "rect" => {
                geometry(&mut content, &st);
                let _ = writeln!(
                    content,
                    "{} {} {} {} re",
                    g(num("x", w)?),
                    g(num("y", h)?),
                    g(num("width", w)?),
                    g(num("height", h)?)
                );
                paint(&mut content, &st, true);
                content.push_str("Q\n");
            }
            "line" => {
                geometry(&mut content, &st);
                let _ = writeln!(
                    content,
                    "{} {} m {} {} l",
                    g(num("x1", w)?),
                    g(num("y1", h)?),
                    g(num("x2", w)?),
                    g(num("y2", h)?)
                );
                let mut s2 = st.clone();
                s2.fill = None;
                paint(&mut content, &s2, false);
                content.push_str("Q\n");
            }
            "polyline" | "polygon" => {
                let p = numbers(a.get("points").map_or("", String::as_str))?;
                if p.len() >= 4 {
                    geometry(&mut content, &st);
                    for (k, xy) in p.chunks(2).enumerate() {
                        if xy.len() == 2 {
                            let op = if k == 0 { "m" } else { "l" };
                            let _ = writeln!(content, "{} {} {op}", g(xy[0]), g(xy[1]));
                        }
                    }
                    if tag.name == "polygon" {
                        content.push_str("h\n");
                    }
                    paint(&mut content, &st, true);
                    content.push_str("Q\n");
                }
            }
            "circle" => {
                geometry(&mut content, &st);
                circle(&mut content, num("cx", w)?, num("cy", h)?, num("r", w)?);
                paint(&mut content, &st, true);
                content.push_str("Q\n");
            }
            "path" => {
                geometry(&mut content, &st);
                path_data(&mut content, a.get("d").map_or("", String::as_str))?;
                paint(&mut content, &st, true);
                content.push_str("Q\n");
            }
            "text" => {
                pending_text = Some((num("x", w)?, num("y", h)?, st.clone()));
            }
            other => return Err(PdfError(format!("<{other}> is not one of our primitives"))),
        }
        if tag.name == "title" {
            in_title += 1;
        }
        if !tag.empty {
            stack.push((tag.name, st));
        } else if tag.name == "title" {
            in_title -= 1;
        }
    }
    if !stack.is_empty() {
        return Err(PdfError("unclosed elements".into()));
    }
    Ok(assemble(w, h, &content))
}

fn text_op(c: &mut String, text: &str, x: f64, y: f64, st: &Style, h: f64) {
    let bytes: Vec<u8> = text.chars().map(win_ansi).collect();
    let width = text_width(&bytes, st.font_size);
    let dx = match st.anchor.as_str() {
        "middle" => -width / 2.0,
        "end" => -width,
        _ => 0.0,
    };
    // Text space: the element's transform, then the position, then y flipped back up
    // (glyphs are upright in PDF space).
    let m = M([1.0, 0.0, 0.0, -1.0, 0.0, h])
        .then_inner(&st.ctm)
        .then_inner(&M::translate(x + dx, y))
        .then_inner(&M([1.0, 0.0, 0.0, -1.0, 0.0, 0.0]));
    let [r, gg, b] = st.fill.unwrap_or([0.0; 3]);
    let _ = writeln!(
        c,
        "BT {} {} {} rg /F1 {} Tf {} {} {} {} {} {} Tm {} Tj ET",
        g(r),
        g(gg),
        g(b),
        g(st.font_size),
        g(m.0[0]),
        g(m.0[1]),
        g(m.0[2]),
        g(m.0[3]),
        g(m.0[4]),
        g(m.0[5]),
        pdf_string(&bytes)
    );
}

/// The file: catalog, pages, page, font, content; a classic xref table.
fn assemble(w: f64, h: f64, content: &str) -> Vec<u8> {
    let objects = [
        "<< /Type /Catalog /Pages 2 0 R >>".to_string(),
        "<< /Type /Pages /Kids [3 0 R] /Count 1 >>".to_string(),
        format!(
            "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {} {}] /Resources << /Font << /F1 4 0 R >> >> /Contents 5 0 R >>",
            g(w),
            g(h)
        ),
        "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica /Encoding /WinAnsiEncoding >>"
            .to_string(),
        format!(
            "<< /Length {} >>\nstream\n{content}endstream",
            content.len()
        ),
    ];
    let mut out: Vec<u8> = b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n".to_vec();
    let mut offsets = Vec::new();
    for (k, o) in objects.iter().enumerate() {
        offsets.push(out.len());
        out.extend_from_slice(format!("{} 0 obj\n{o}\nendobj\n", k + 1).as_bytes());
    }
    let xref = out.len();
    let mut x = format!("xref\n0 {}\n0000000000 65535 f \n", objects.len() + 1);
    for o in offsets {
        // Each entry is exactly 20 bytes, ending in space and newline.
        x.push_str(&format!("{o:010} 00000 n \n"));
    }
    let _ = write!(
        x,
        "trailer\n<< /Size {} /Root 1 0 R >>\nstartxref\n{xref}\n%%EOF\n",
        objects.len() + 1
    );
    out.extend_from_slice(x.as_bytes());
    out
}

/// Checks the structure of a PDF written by [`svg_to_pdf`]: header, every xref entry
/// pointing at its object, `startxref` pointing at the xref table, the trailer's size,
/// `%%EOF` at the end. For the tests (ours and the report's).
pub fn check_structure(pdf: &[u8]) -> Result<(), String> {
    if !pdf.starts_with(b"%PDF-") {
        return Err("no %PDF- header".into());
    }
    // Offsets are bytes: search the bytes (the header's binary comment is not UTF-8).
    let find_last = |needle: &[u8]| pdf.windows(needle.len()).rposition(|w| w == needle);
    let tail = String::from_utf8_lossy(&pdf[pdf.len().saturating_sub(64)..]).into_owned();
    if !tail.trim_end().ends_with("%%EOF") {
        return Err("no %%EOF at the end".into());
    }
    let sx = find_last(b"startxref").ok_or("no startxref")?;
    let after = String::from_utf8_lossy(&pdf[sx + 9..]).into_owned();
    let at: usize = after
        .split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .ok_or("startxref has no offset")?;
    if !pdf.get(at..).is_some_and(|r| r.starts_with(b"xref")) {
        return Err(format!("startxref {at} does not point at the xref table"));
    }
    let text = String::from_utf8_lossy(&pdf[at..]).into_owned();
    let mut lines = text.lines().skip(1);
    let header = lines.next().ok_or("empty xref")?;
    let count: usize = header
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .ok_or("bad xref subsection")?;
    for k in 0..count {
        let line = lines.next().ok_or("short xref")?;
        if k == 0 {
            continue;
        }
        let off: usize = line
            .get(..10)
            .and_then(|v| v.parse().ok())
            .ok_or("bad xref entry")?;
        if !pdf
            .get(off..)
            .is_some_and(|r| r.starts_with(format!("{k} 0 obj").as_bytes()))
        {
            return Err(format!(
                "xref entry {k} ({off}) does not point at object {k}"
            ));
        }
    }
    let trailer = &text[text.find("trailer").ok_or("no trailer")?..];
    if !trailer.contains(&format!("/Size {count}")) {
        return Err("the trailer's /Size differs from the xref".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SVG: &str = r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 100" width="200" height="100" font-size="12">
<title>t</title><rect width="100%" height="100%" fill="white"/>
<g transform="translate(10 5)"><circle cx="5" cy="5" r="3" fill="#0072b2"/><path d="M0 0V10h5Z" stroke="black" fill="none"/></g>
<text x="100" y="50" text-anchor="middle">x (m) &amp; (y)</text>
<text transform="translate(16 50) rotate(-90)" text-anchor="middle">y (m)</text>
</svg>
"##;

    #[test]
    fn converts_our_primitives_and_keeps_text() {
        let pdf = svg_to_pdf(SVG).unwrap();
        check_structure(&pdf).unwrap();
        let s = String::from_utf8_lossy(&pdf);
        assert!(s.contains(r"(x \(m\) & \(y\)) Tj"), "{s}");
        assert!(
            s.contains("(y (m)) Tj".replace("(m)", r"\(m\)").as_str()),
            "{s}"
        );
        assert!(s.contains("/MediaBox [0 0 200 100]"));
        // Deterministic.
        assert_eq!(pdf, svg_to_pdf(SVG).unwrap());
    }

    #[test]
    fn refuses_what_it_does_not_draw() {
        let e = svg_to_pdf(r#"<svg viewBox="0 0 10 10"><ellipse rx="1"/></svg>"#).unwrap_err();
        assert!(e.0.contains("ellipse"), "{e}");
        assert!(svg_to_pdf(r#"<svg viewBox="0 0 10 10"><g></svg>"#).is_err());
    }

    #[test]
    fn widths_match_helvetica() {
        assert_eq!(
            text_width(b"x (m)", 1000.0),
            500.0 + 278.0 + 333.0 + 833.0 + 333.0
        );
        assert_eq!(win_ansi('é'), 0xe9);
    }

    #[test]
    fn a_broken_file_fails_the_check() {
        let mut pdf = svg_to_pdf(SVG).unwrap();
        pdf.insert(20, b' ');
        assert!(check_structure(&pdf).is_err());
    }
}
