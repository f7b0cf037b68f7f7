//! The report's charts as SVG, drawn by hand (deterministic bytes, no fonts to embed):
//! grouped bar charts with error bars, and grouped box plots in the authors' style.

use std::fmt::Write;

use crate::stats::BoxStats;

/// Colours of the algorithms, in the order of `ORDER` (colour-blind-safe palette).
const ORDER: [&str; 6] = ["wf", "com", "com1", "bug2", "alg1", "alg2"];
const COLOURS: [&str; 6] = [
    "#7f7f7f", "#0072b2", "#e69f00", "#009e73", "#cc79a7", "#d55e00",
];

/// The colour of an algorithm.
pub fn colour(algorithm: &str) -> &'static str {
    ORDER
        .iter()
        .position(|a| *a == algorithm)
        .map_or("#56b4e9", |k| COLOURS[k])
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
