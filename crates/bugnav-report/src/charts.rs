//! The report's charts as SVG, drawn by hand (deterministic bytes, no fonts to embed):
//! grouped bar charts with error bars, and grouped box plots in the authors' style.

use std::fmt::Write;

use crate::stats::BoxStats;

/// Colours of the algorithms, in the order of `ORDER` (colour-blind-safe palette).
const ORDER: [&str; 6] = ["wf", "com", "com1", "bug2", "alg1", "alg2"];
const COLOURS: [&str; 6] = [
    "#7f7f7f", "#0072b2", "#e69f00", "#009e73", "#cc79a7", "#d55e00",
];

/// Colours of the other registered behaviours, in registry order: chosen apart from
/// the six above and from each other (Paul Tol's muted scheme, then others).
const MORE_COLOURS: [&str; 17] = [
    "#332288", "#88ccee", "#44aa99", "#117733", "#999933", "#ddcc77", "#882255", "#aa4499",
    "#661100", "#ee3377", "#cc3311", "#000000", "#56b4e9", "#a6761d", "#7570b3", "#b2df8a",
    "#fb9a99",
];

/// The colour of an algorithm: the paper's six keep theirs, the rest of the registry
/// take one each in registry order, and any other (an external behaviour) a light blue.
pub fn colour(algorithm: &str) -> &'static str {
    if let Some(k) = ORDER.iter().position(|a| *a == algorithm) {
        return COLOURS[k];
    }
    bugnav_sim::registry::ALGORITHMS
        .iter()
        .filter(|a| !ORDER.contains(&a.name))
        .position(|a| a.name == algorithm)
        .map_or("#5f9ea0", |k| MORE_COLOURS[k % MORE_COLOURS.len()])
}

const W: f64 = 720.0;
const H: f64 = 340.0;
const LEFT: f64 = 60.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 70.0;

/// Text escaped for HTML and SVG.
pub(crate) fn esc(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn frame(
    s: &mut String,
    title: &str,
    y_label: &str,
    y_max: f64,
    ticks: &[f64],
    y_of: &dyn Fn(f64) -> f64,
) {
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" width="{W}" height="{H}" font-family="sans-serif" font-size="12" role="img">"#
    );
    let _ = writeln!(
        s,
        r#"<title>{}</title><rect width="100%" height="100%" fill="white"/>"#,
        esc(title)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="20" font-size="14" text-anchor="middle">{}</text>"#,
        W / 2.0,
        esc(title)
    );
    for &t in ticks {
        let y = y_of(t);
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" x2="{}" y1="{y:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{t}</text>"##,
            W - RIGHT,
            LEFT - 6.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        s,
        r#"<text transform="translate(16 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
        TOP + (H - TOP - BOTTOM) / 2.0,
        esc(y_label)
    );
    let _ = writeln!(
        s,
        r#"<line x1="{LEFT}" x2="{LEFT}" y1="{TOP}" y2="{:.1}" stroke="black"/>"#,
        y_of(0.0)
    );
    let _ = y_max;
}

fn legend(s: &mut String, series: &[&str]) {
    let mut x = LEFT;
    for name in series {
        let _ = writeln!(
            s,
            r#"<rect x="{x:.1}" y="{:.1}" width="12" height="12" fill="{}"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            H - 22.0,
            colour(name),
            x + 16.0,
            H - 12.0,
            esc(name)
        );
        x += 24.0 + 8.0 * name.len() as f64 + 20.0;
    }
}

fn group_labels(s: &mut String, groups: &[String], gw: f64, x_label: &str) {
    for (g, label) in groups.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            LEFT + gw * (g as f64 + 0.5),
            H - BOTTOM + 16.0,
            esc(label)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        LEFT + (W - LEFT - RIGHT) / 2.0,
        H - BOTTOM + 34.0,
        esc(x_label)
    );
}

/// One bar: value and its interval (all in percent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bar {
    /// Height.
    pub value: f64,
    /// Lower end of the error bar.
    pub lo: f64,
    /// Upper end of the error bar.
    pub hi: f64,
    /// The lowest and highest rate across map sets, when there are several (drawn as
    /// two short grey ticks across the bar).
    pub sets: Option<(f64, f64)>,
}

/// A grouped bar chart (groups along x, one bar per series in each group) with error
/// bars, 0-100 %.
pub fn bar_chart(
    title: &str,
    x_label: &str,
    groups: &[String],
    series: &[(&str, Vec<Option<Bar>>)],
) -> String {
    let mut s = String::new();
    let plot_h = H - TOP - BOTTOM;
    let y_of = |v: f64| TOP + plot_h * (1.0 - v / 100.0);
    frame(
        &mut s,
        title,
        "reached the goal (%), 95 % Wilson interval",
        100.0,
        &[0.0, 20.0, 40.0, 60.0, 80.0, 100.0],
        &y_of,
    );
    let gw = (W - LEFT - RIGHT) / groups.len().max(1) as f64;
    let bw = gw * 0.8 / series.len().max(1) as f64;
    for (k, (name, bars)) in series.iter().enumerate() {
        for (g, bar) in bars.iter().enumerate() {
            let Some(b) = bar else { continue };
            let x = LEFT + gw * g as f64 + gw * 0.1 + bw * k as f64;
            let _ = writeln!(
                s,
                r#"<rect x="{x:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}"><title>{name}: {:.1} % [{:.1}, {:.1}]</title></rect>"#,
                y_of(b.value),
                bw * 0.9,
                y_of(0.0) - y_of(b.value),
                colour(name),
                b.value,
                b.lo,
                b.hi
            );
            let cx = x + bw * 0.45;
            let _ = writeln!(
                s,
                r#"<path d="M{cx:.1} {:.1}V{:.1}M{:.1} {:.1}h{:.1}M{:.1} {:.1}h{:.1}" stroke="black" fill="none"/>"#,
                y_of(b.lo),
                y_of(b.hi),
                cx - 3.0,
                y_of(b.lo),
                6.0,
                cx - 3.0,
                y_of(b.hi),
                6.0
            );
            if let Some((lo, hi)) = b.sets {
                let _ = writeln!(
                    s,
                    r##"<path d="M{x:.1} {:.1}h{w:.1}M{x:.1} {:.1}h{w:.1}" stroke="#555" stroke-width="2" fill="none"><title>{name}: map sets {lo:.1}-{hi:.1} %</title></path>"##,
                    y_of(lo),
                    y_of(hi),
                    w = bw * 0.9
                );
            }
        }
    }
    group_labels(&mut s, groups, gw, x_label);
    legend(&mut s, &series.iter().map(|(n, _)| *n).collect::<Vec<_>>());
    s.push_str("</svg>\n");
    s
}

/// Grouped box plots (Tukey hinges, whiskers to the most extreme value within 1.5 IQR,
/// outliers as grey dots, the mean as a circle), y clipped to `[0, y_max]` as the
/// authors' plots were (ylim 0-10).
pub fn box_chart(
    title: &str,
    x_label: &str,
    groups: &[String],
    series: &[(&str, Vec<Option<BoxStats>>)],
    y_max: f64,
) -> String {
    let mut s = String::new();
    let plot_h = H - TOP - BOTTOM;
    let clip = |v: f64| v.clamp(0.0, y_max);
    let y_of = |v: f64| TOP + plot_h * (1.0 - clip(v) / y_max);
    let ticks: Vec<f64> = (0..=5)
        .map(|k| (y_max / 5.0 * k as f64 * 10.0).round() / 10.0)
        .collect();
    frame(
        &mut s,
        title,
        "trajectory length / A*",
        y_max,
        &ticks,
        &y_of,
    );
    let gw = (W - LEFT - RIGHT) / groups.len().max(1) as f64;
    let bw = gw * 0.8 / series.len().max(1) as f64;
    for (k, (name, boxes)) in series.iter().enumerate() {
        for (g, b) in boxes.iter().enumerate() {
            let Some(b) = b else { continue };
            let x = LEFT + gw * g as f64 + gw * 0.1 + bw * k as f64;
            let (x0, x1, cx) = (x + bw * 0.1, x + bw * 0.8, x + bw * 0.45);
            let c = colour(name);
            let tip = format!(
                "{name}: median {:.2}, hinges {:.2}-{:.2}, whiskers {:.2}-{:.2}, mean {:.2}, n {}",
                b.median, b.q1, b.q3, b.lower_whisker, b.upper_whisker, b.mean, b.n
            );
            let _ = writeln!(s, r#"<g><title>{}</title>"#, esc(&tip));
            let _ = writeln!(
                s,
                r#"<path d="M{cx:.1} {:.1}V{:.1}M{cx:.1} {:.1}V{:.1}" stroke="{c}" stroke-dasharray="3 2" fill="none"/>"#,
                y_of(b.lower_whisker),
                y_of(b.q1),
                y_of(b.q3),
                y_of(b.upper_whisker)
            );
            let (top, bottom) = (y_of(b.q3), y_of(b.q1));
            let _ = writeln!(
                s,
                r#"<rect x="{x0:.1}" y="{top:.1}" width="{:.1}" height="{:.1}" fill="{c}" fill-opacity="0.35" stroke="{c}"/>"#,
                x1 - x0,
                (bottom - top).max(0.5)
            );
            let _ = writeln!(
                s,
                r#"<path d="M{x0:.1} {:.1}H{x1:.1}" stroke="black" stroke-width="2"/>"#,
                y_of(b.median)
            );
            for w in [b.lower_whisker, b.upper_whisker] {
                let _ = writeln!(
                    s,
                    r#"<path d="M{:.1} {:.1}h{:.1}" stroke="{c}"/>"#,
                    cx - bw * 0.2,
                    y_of(w),
                    bw * 0.4
                );
            }
            for o in &b.outliers {
                let _ = writeln!(
                    s,
                    r##"<circle cx="{cx:.1}" cy="{:.1}" r="1.6" fill="#999"/>"##,
                    y_of(*o)
                );
            }
            let _ = writeln!(
                s,
                r#"<circle cx="{cx:.1}" cy="{:.1}" r="3" fill="white" stroke="black"/></g>"#,
                y_of(b.mean)
            );
        }
    }
    group_labels(&mut s, groups, gw, x_label);
    legend(&mut s, &series.iter().map(|(n, _)| *n).collect::<Vec<_>>());
    s.push_str("</svg>\n");
    s
}

/// One line of a [`line_panels`] chart: an algorithm's values at the panel's x.
pub struct Series {
    /// The algorithm (its colour and legend entry).
    pub name: String,
    /// One value per x, in percent; `None` leaves a gap.
    pub values: Vec<Option<f64>>,
    /// Drawn faint: values carried over rather than measured (a behaviour that cannot
    /// sense the panel's noise keeps its noise-free rate).
    pub faint: bool,
}

/// One panel of a [`line_panels`] chart.
pub struct LinePanel {
    /// Its title (the noise axis).
    pub title: String,
    /// The x of each point, in the axis's units.
    pub x: Vec<f64>,
    /// The lines.
    pub series: Vec<Series>,
}

/// Small line charts side by side, three to a row, 0-100 % on y, with one legend of
/// every series name on the right: the survey's robustness profiles.
pub fn line_panels(title: &str, y_label: &str, panels: &[LinePanel]) -> String {
    const PW: f64 = 300.0;
    const PH: f64 = 230.0;
    const COLS: usize = 3;
    const LEGEND: f64 = 170.0;
    let rows = panels.len().div_ceil(COLS).max(1);
    let names: Vec<&str> = {
        let mut v: Vec<&str> = Vec::new();
        for p in panels {
            for sr in &p.series {
                if !v.contains(&sr.name.as_str()) {
                    v.push(&sr.name);
                }
            }
        }
        v
    };
    let w = PW * COLS as f64 + LEGEND;
    let h = (40.0 + PH * rows as f64).max(60.0 + 14.0 * names.len() as f64);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" font-family="sans-serif" font-size="11" role="img">"#
    );
    let _ = writeln!(
        s,
        r#"<title>{t}</title><rect width="100%" height="100%" fill="white"/><text x="{:.1}" y="20" font-size="14" text-anchor="middle">{t}</text>"#,
        PW * COLS as f64 / 2.0,
        t = esc(title)
    );
    for (k, p) in panels.iter().enumerate() {
        let (ox, oy) = (PW * (k % COLS) as f64, 30.0 + PH * (k / COLS) as f64);
        let (l, r, t, b) = (ox + 42.0, ox + PW - 12.0, oy + 22.0, oy + PH - 36.0);
        let (x0, x1) =
            p.x.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, z), v| {
                    (a.min(*v), z.max(*v))
                });
        let span = if x1 > x0 { x1 - x0 } else { 1.0 };
        let xs = |v: f64| l + (r - l) * (v - x0) / span;
        let ys = |v: f64| b - (b - t) * v.clamp(0.0, 100.0) / 100.0;
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            (l + r) / 2.0,
            oy + 14.0,
            esc(&p.title)
        );
        for v in [0.0, 25.0, 50.0, 75.0, 100.0] {
            let _ = writeln!(
                s,
                r##"<line x1="{l:.1}" x2="{r:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#e4e4e4"/><text x="{:.1}" y="{:.1}" text-anchor="end">{v}</text>"##,
                l - 4.0,
                ys(v) + 4.0,
                y = ys(v),
            );
        }
        for &x in &p.x {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{x}</text>"#,
                xs(x),
                b + 14.0
            );
        }
        let _ = writeln!(
            s,
            r#"<path d="M{l:.1} {t:.1}V{b:.1}H{r:.1}" stroke="black" fill="none"/>"#
        );
        if k % COLS == 0 {
            let _ = writeln!(
                s,
                r#"<text transform="translate({:.1} {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
                ox + 10.0,
                (t + b) / 2.0,
                esc(y_label)
            );
        }
        // Faint lines first, so that measured ones are drawn over them.
        for faint in [true, false] {
            for sr in p.series.iter().filter(|sr| sr.faint == faint) {
                let c = colour(&sr.name);
                let mut d = String::new();
                let mut pen = false;
                for (x, v) in p.x.iter().zip(&sr.values) {
                    match v {
                        Some(v) => {
                            let _ = write!(
                                d,
                                "{}{:.1} {:.1}",
                                if pen { "L" } else { "M" },
                                xs(*x),
                                ys(*v)
                            );
                            pen = true;
                        }
                        None => pen = false,
                    }
                }
                let style = if faint {
                    r#" stroke-opacity="0.35" stroke-dasharray="4 3""#
                } else {
                    ""
                };
                let _ = writeln!(
                    s,
                    r#"<path d="{d}" stroke="{c}" stroke-width="{}" fill="none"{style}><title>{}</title></path>"#,
                    if faint { 1.0 } else { 1.6 },
                    esc(&sr.name)
                );
                if !faint {
                    for (x, v) in p.x.iter().zip(&sr.values) {
                        if let Some(v) = v {
                            let _ = writeln!(
                                s,
                                r#"<circle cx="{:.1}" cy="{:.1}" r="2" fill="{c}"><title>{}: {v:.1} %</title></circle>"#,
                                xs(*x),
                                ys(*v),
                                esc(&sr.name)
                            );
                        }
                    }
                }
            }
        }
    }
    let lx = PW * COLS as f64 + 10.0;
    for (k, n) in names.iter().enumerate() {
        let y = 44.0 + 14.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<path d="M{lx:.1} {:.1}h18" stroke="{}" stroke-width="2"/><text x="{:.1}" y="{y:.1}">{}</text>"#,
            y - 4.0,
            colour(n),
            lx + 24.0,
            esc(n)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// One point of a [`scatter`] chart.
pub struct Point {
    /// Its label (an algorithm: also its colour).
    pub name: String,
    /// x.
    pub x: f64,
    /// y, percent, and its interval.
    pub y: f64,
    /// The interval's lower end, percent.
    pub lo: f64,
    /// The interval's upper end, percent.
    pub hi: f64,
    /// The marker: 0 a circle, 1 a square, 2 a triangle.
    pub marker: usize,
}

/// A labelled scatter of percentages (with vertical interval bars) against a linear x
/// from 0, markers explained by `markers`: the survey's success against memory.
pub fn scatter(
    title: &str,
    x_label: &str,
    y_label: &str,
    markers: &[&str],
    points: &[Point],
) -> String {
    let (w, h) = (W + 180.0, H + 80.0);
    let (l, r, t, b) = (LEFT, w - RIGHT - 190.0, TOP, h - 60.0);
    let r_edge = r + 40.0;
    let x_max = points.iter().map(|p| p.x).fold(1.0, f64::max);
    let step = [16.0, 32.0, 64.0, 128.0, 256.0]
        .into_iter()
        .find(|s| x_max / s <= 8.0)
        .unwrap_or(512.0);
    let x_top = (x_max / step).ceil() * step;
    let xs = |v: f64| l + (r - l) * v / x_top;
    let ys = |v: f64| b - (b - t) * v.clamp(0.0, 100.0) / 100.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" font-family="sans-serif" font-size="11" role="img">"#
    );
    let _ = writeln!(
        s,
        r#"<title>{t}</title><rect width="100%" height="100%" fill="white"/><text x="{:.1}" y="20" font-size="14" text-anchor="middle">{t}</text>"#,
        w / 2.0,
        t = esc(title)
    );
    for v in [0.0, 20.0, 40.0, 60.0, 80.0, 100.0] {
        let _ = writeln!(
            s,
            r##"<line x1="{l:.1}" x2="{r:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#e4e4e4"/><text x="{:.1}" y="{:.1}" text-anchor="end">{v}</text>"##,
            l - 4.0,
            ys(v) + 4.0,
            y = ys(v),
        );
    }
    let mut v = 0.0;
    while v <= x_top {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{v}</text>"#,
            xs(v),
            b + 14.0
        );
        v += step;
    }
    let _ = writeln!(
        s,
        r#"<path d="M{l:.1} {t:.1}V{b:.1}H{r:.1}" stroke="black" fill="none"/><text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text><text transform="translate(16 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
        (l + r) / 2.0,
        b + 32.0,
        esc(x_label),
        (t + b) / 2.0,
        esc(y_label)
    );
    let mark = |s: &mut String, m: usize, x: f64, y: f64, c: &str, tip: &str| {
        let body = match m {
            0 => format!(r#"<circle cx="{x:.1}" cy="{y:.1}" r="4.5""#),
            1 => format!(
                r#"<rect x="{:.1}" y="{:.1}" width="9" height="9""#,
                x - 4.5,
                y - 4.5
            ),
            _ => format!(
                r#"<path d="M{x:.1} {:.1}L{:.1} {:.1}H{:.1}Z""#,
                y - 5.5,
                x + 5.0,
                y + 4.0,
                x - 5.0
            ),
        };
        let _ = writeln!(
            s,
            r#"{body} fill="{c}" stroke="black" stroke-width="0.6"><title>{}</title></{}>"#,
            esc(tip),
            match m {
                0 => "circle",
                1 => "rect",
                _ => "path",
            }
        );
    };
    // Each label at the first of eight places about its point that overlaps no label
    // placed before it and no marker (else at the place of fewest overlaps), the
    // highest points first.
    type Rect = (f64, f64, f64, f64);
    let hits = |a: &Rect, b: &Rect| a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
    let markers_at: Vec<Rect> = points
        .iter()
        .map(|p| (xs(p.x) - 5.0, ys(p.y) - 5.0, xs(p.x) + 5.0, ys(p.y) + 5.0))
        .collect();
    let mut placed: Vec<Rect> = Vec::new();
    let mut order: Vec<&Point> = points.iter().collect();
    order.sort_by(|a, b| b.y.total_cmp(&a.y).then(a.x.total_cmp(&b.x)));
    for p in order {
        let c = colour(&p.name);
        let (x, y) = (xs(p.x), ys(p.y));
        let tw = 5.6 * p.name.chars().count() as f64;
        // (dx, baseline dy, anchored at the end).
        let places = [
            (7.0, 3.5, false),
            (-7.0, 3.5, true),
            (5.0, -7.0, false),
            (-5.0, -7.0, true),
            (5.0, 14.0, false),
            (-5.0, 14.0, true),
            (-tw / 2.0, -9.0, false),
            (-tw / 2.0, 18.0, false),
        ];
        let rect = |(dx, dy, end): (f64, f64, bool)| -> Rect {
            let x0 = if end { x + dx - tw } else { x + dx };
            (x0, y + dy - 9.0, x0 + tw, y + dy + 1.0)
        };
        let overlaps = |place: (f64, f64, bool)| {
            let r = rect(place);
            placed.iter().filter(|o| hits(&r, o)).count()
                + markers_at.iter().filter(|o| hits(&r, o)).count()
                + usize::from(r.0 < l || r.2 > r_edge)
        };
        let best = places
            .iter()
            .copied()
            .min_by_key(|pl| overlaps(*pl))
            .expect("eight places");
        placed.push(rect(best));
        let (lx, ly) = (x + best.0, y + best.1);
        let anchor = if best.2 { " text-anchor=\"end\"" } else { "" };
        let _ = writeln!(
            s,
            r#"<path d="M{x:.1} {:.1}V{:.1}" stroke="{c}" stroke-width="1.2"/>"#,
            ys(p.lo),
            ys(p.hi)
        );
        let tip = format!(
            "{}: {} bytes, {:.1} % [{:.1}, {:.1}]",
            p.name, p.x, p.y, p.lo, p.hi
        );
        mark(&mut s, p.marker, x, y, c, &tip);
        let _ = writeln!(
            s,
            r#"<text x="{lx:.1}" y="{ly:.1}" font-size="10"{anchor}>{}</text>"#,
            esc(&p.name)
        );
    }
    for (k, m) in markers.iter().enumerate() {
        let y = t + 12.0 + 18.0 * k as f64;
        mark(&mut s, k, r + 20.0, y, "#ddd", m);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}">{}</text>"#,
            r + 30.0,
            y + 4.0,
            esc(m)
        );
    }
    s.push_str("</svg>\n");
    s
}
