//! Small multiples: one panel per run on the same map at the same scale, in a grid, for
//! figures meant for a paper (the report's trajectory figures).
//!
//! Every panel carries its own axes in metres (ticks, "x (m)", "y (m)"), a scale bar,
//! arrowheads along the path for its direction, hit and leave points in the path's own
//! colour with distinct shapes, and the start and target in black with shapes of their
//! own; one legend under the grid explains the shapes. Like [`crate::Picture`] the
//! SVG is hand-written: deterministic bytes, generic font names only (nothing to
//! embed), and only the elements that `crate::pdf` converts.

use std::fmt::Write;

use bugnav_core::geometry::double::Vec2;
use bugnav_sim::map::Map;

/// Pixels per metre in a panel (a 14 m arena is 280 px wide).
const SCALE: f64 = 20.0;
/// Space for the panel title, px.
const TITLE_H: f64 = 34.0;
/// Space left of the map for the y ticks and label, px.
const AXIS_W: f64 = 44.0;
/// Space under the map for the x ticks and label, px.
const AXIS_H: f64 = 38.0;
/// Space right of the map, px.
const PAD: f64 = 14.0;
/// Height of the figure title, px.
const HEAD: f64 = 28.0;
/// Height of the legend, px.
const LEGEND_H: f64 = 34.0;
/// Arrowheads along each path.
const ARROWS: usize = 5;
/// Points closer than this to the last kept one are dropped, m: well under a pixel, so
/// the picture is the same and a long episode does not make a huge file.
const THIN: f64 = 0.02;

/// What happened at a marked point of a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// The robot met an obstacle and started following it.
    Hit,
    /// The robot left the obstacle.
    Leave,
}

/// One panel: one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// First title line (the algorithm, or the algorithm and noise level).
    pub title: String,
    /// Second title line (the outcome).
    pub subtitle: String,
    /// The path, in order.
    pub path: Vec<Vec2>,
    /// Its colour (SVG hex colour); the run's hit and leave points are drawn in it too.
    pub color: &'static str,
    /// Hit and leave points.
    pub events: Vec<(Vec2, EventKind)>,
}

/// A grid of [`Panel`]s on one map.
///
/// ```
/// use bugnav_viz::panels::{EventKind, Panel, SmallMultiples};
/// use bugnav_core::geometry::double::Vec2;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let map = bugnav_sim::Map::load(path).unwrap();
/// let panel = |t: &str| Panel {
///     title: t.into(),
///     subtitle: "reached".into(),
///     path: vec![Vec2::new(-4.0, -4.0), Vec2::new(0.0, -3.0)],
///     color: "#0072b2",
///     events: vec![(Vec2::new(0.0, -3.0), EventKind::Hit)],
/// };
/// let svg = SmallMultiples::new(&map, "demo", vec![panel("a"), panel("b"), panel("c")]).render();
/// assert_eq!(svg.matches(r#"class="panel""#).count(), 3);
/// ```
#[derive(Clone, Debug)]
pub struct SmallMultiples<'a> {
    map: &'a Map,
    title: String,
    panels: Vec<Panel>,
    columns: usize,
}

use crate::f;

/// The tick step, m: the first of 1, 2, 5, 10, ... giving at most 8 intervals.
fn tick_step(span: f64) -> f64 {
    let mut step = 1.0;
    for k in 0..12 {
        let s = [1.0, 2.0, 5.0][k % 3] * 10f64.powi((k / 3) as i32);
        step = s;
        if span / s <= 8.0 {
            break;
        }
    }
    step
}

/// Tick positions, m: the multiples of `step` in `[lo, hi]`.
fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn label(v: f64) -> String {
    let r = if v.abs() < 1e-9 { 0.0 } else { v };
    if (r - r.round()).abs() < 1e-9 {
        format!("{}", r.round() as i64)
    } else {
        format!("{r:.1}")
    }
}

fn thin(points: &[Vec2]) -> Vec<Vec2> {
    let mut kept: Vec<Vec2> = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let far = kept
            .last()
            .is_none_or(|q| (p.x - q.x).hypot(p.y - q.y) >= THIN);
        if far || k + 1 == points.len() {
            kept.push(*p);
        }
    }
    kept
}

/// A filled triangle pointing along `(dx, dy)` (pixel space), centred at `(x, y)`.
fn arrowhead(x: f64, y: f64, dx: f64, dy: f64, size: f64) -> String {
    let n = dx.hypot(dy);
    let (ux, uy) = (dx / n, dy / n);
    let (px, py) = (-uy, ux);
    let tip = (x + ux * size, y + uy * size);
    let b1 = (
        x - ux * size * 0.6 + px * size * 0.7,
        y - uy * size * 0.6 + py * size * 0.7,
    );
    let b2 = (
        x - ux * size * 0.6 - px * size * 0.7,
        y - uy * size * 0.6 - py * size * 0.7,
    );
    format!(
        "{},{} {},{} {},{}",
        f(tip.0),
        f(tip.1),
        f(b1.0),
        f(b1.1),
        f(b2.0),
        f(b2.1)
    )
}

/// The hit symbol: a filled triangle, point up.
fn hit_symbol(x: f64, y: f64, color: &str, title: &str) -> String {
    format!(
        r#"<polygon points="{},{} {},{} {},{}" fill="{color}" stroke="white" stroke-width="0.8"><title>{title}</title></polygon>"#,
        f(x),
        f(y - 5.5),
        f(x + 5.0),
        f(y + 3.5),
        f(x - 5.0),
        f(y + 3.5)
    )
}

/// The leave symbol: a hollow square.
fn leave_symbol(x: f64, y: f64, color: &str, title: &str) -> String {
    format!(
        r#"<rect x="{}" y="{}" width="8" height="8" fill="white" stroke="{color}" stroke-width="1.8"><title>{title}</title></rect>"#,
        f(x - 4.0),
        f(y - 4.0)
    )
}

/// The start symbol: a white disc with a thick black ring.
fn start_symbol(x: f64, y: f64) -> String {
    format!(
        r#"<circle cx="{}" cy="{}" r="5" fill="white" stroke="black" stroke-width="2.5"><title>start</title></circle>"#,
        f(x),
        f(y)
    )
}

/// The target symbol: a black five-pointed star.
fn target_symbol(x: f64, y: f64) -> String {
    let pts: Vec<String> = (0..10)
        .map(|k| {
            let r = if k % 2 == 0 { 7.0 } else { 3.0 };
            let a = std::f64::consts::PI * (k as f64) / 5.0;
            format!("{},{}", f(x + r * a.sin()), f(y - r * a.cos()))
        })
        .collect();
    format!(
        r#"<polygon points="{}" fill="black"><title>target</title></polygon>"#,
        pts.join(" ")
    )
}

impl<'a> SmallMultiples<'a> {
    /// A grid of `panels` on `map` under a title; up to three columns.
    pub fn new(map: &'a Map, title: &str, panels: Vec<Panel>) -> Self {
        let columns = panels.len().clamp(1, 3);
        SmallMultiples {
            map,
            title: title.to_string(),
            panels,
            columns,
        }
    }

    /// Sets the number of columns (at least 1).
    pub fn columns(&mut self, columns: usize) -> &mut Self {
        self.columns = columns.max(1);
        self
    }

    fn map_size(&self) -> (f64, f64) {
        let a = &self.map.arena;
        ((a.max[0] - a.min[0]) * SCALE, (a.max[1] - a.min[1]) * SCALE)
    }

    fn panel_size(&self) -> (f64, f64) {
        let (mw, mh) = self.map_size();
        (AXIS_W + mw + PAD, TITLE_H + mh + AXIS_H)
    }

    /// Pixel position in a panel's own coordinates.
    fn px(&self, p: Vec2) -> (f64, f64) {
        let a = &self.map.arena;
        (
            AXIS_W + (p.x - a.min[0]) * SCALE,
            TITLE_H + (a.max[1] - p.y) * SCALE,
        )
    }

    /// The SVG document.
    pub fn render(&self) -> String {
        let (pw, ph) = self.panel_size();
        let cols = self.columns.min(self.panels.len().max(1));
        let rows = self.panels.len().div_ceil(cols).max(1);
        let w = pw * cols as f64;
        let h = HEAD + ph * rows as f64 + LEGEND_H;
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="Helvetica, Arial, sans-serif" font-size="11" role="img">"#,
            f(w),
            f(h),
            f(w),
            f(h)
        );
        let _ = writeln!(
            s,
            r#"<title>{}</title><rect width="100%" height="100%" fill="white"/>"#,
            escape(&self.title)
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="19" font-size="14" text-anchor="middle">{}</text>"#,
            f(w / 2.0),
            escape(&self.title)
        );
        for (k, p) in self.panels.iter().enumerate() {
            let (c, r) = (k % cols, k / cols);
            let _ = writeln!(
                s,
                r#"<g class="panel" transform="translate({} {})">"#,
                f(c as f64 * pw),
                f(HEAD + r as f64 * ph)
            );
            self.panel(&mut s, p);
            s.push_str("</g>\n");
        }
        self.legend(&mut s, h - LEGEND_H + 6.0, w);
        s.push_str("</svg>\n");
        s
    }

    fn panel(&self, s: &mut String, p: &Panel) {
        let a = &self.map.arena;
        let (mw, mh) = self.map_size();
        let (x0, y0) = (AXIS_W, TITLE_H);
        let _ = writeln!(
            s,
            r##"<text x="{}" y="13" font-size="12" text-anchor="middle">{}</text><text x="{}" y="27" font-size="10" fill="#444" text-anchor="middle">{}</text>"##,
            f(x0 + mw / 2.0),
            escape(&p.title),
            f(x0 + mw / 2.0),
            escape(&p.subtitle)
        );
        // Axes: ticks every `step` metres on the bottom and left edges.
        let step = tick_step((a.max[0] - a.min[0]).max(a.max[1] - a.min[1]));
        for t in ticks(a.min[0], a.max[0], step) {
            let (x, _) = self.px(Vec2::new(t, a.min[1]));
            let _ = writeln!(
                s,
                r##"<line x1="{x}" y1="{y}" x2="{x}" y2="{y2}" stroke="black"/><text x="{x}" y="{ty}" font-size="9" text-anchor="middle">{}</text>"##,
                label(t),
                x = f(x),
                y = f(y0 + mh),
                y2 = f(y0 + mh + 4.0),
                ty = f(y0 + mh + 13.0)
            );
        }
        for t in ticks(a.min[1], a.max[1], step) {
            let (_, y) = self.px(Vec2::new(a.min[0], t));
            let _ = writeln!(
                s,
                r##"<line x1="{x}" y1="{y}" x2="{x2}" y2="{y}" stroke="black"/><text x="{tx}" y="{ty}" font-size="9" text-anchor="end">{}</text>"##,
                label(t),
                x = f(x0 - 4.0),
                x2 = f(x0),
                y = f(y),
                tx = f(x0 - 6.0),
                ty = f(y + 3.0)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="10" text-anchor="middle">x (m)</text><text transform="translate({} {}) rotate(-90)" font-size="10" text-anchor="middle">y (m)</text>"#,
            f(x0 + mw / 2.0),
            f(y0 + mh + 28.0),
            f(12.0),
            f(y0 + mh / 2.0)
        );
        // The map.
        crate::walls_svg(
            s,
            self.map,
            |p| self.px(p),
            &crate::WallStyle {
                fill: "#bbb",
                stroke: "#888",
                outline_width: Some("0.5"),
                line_width: "2",
            },
        );
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black" stroke-width="1"/>"#,
            f(x0),
            f(y0),
            f(mw),
            f(mh)
        );
        // Scale bar: one tick step, bottom right inside the arena.
        let bar = step * SCALE;
        let (bx, by) = (x0 + mw - 8.0 - bar, y0 + mh - 8.0);
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="18" fill="white" fill-opacity="0.8"/><path d="M{} {}V{}H{}V{}" fill="none" stroke="black" stroke-width="1.5"/><text x="{}" y="{}" font-size="9" text-anchor="middle">{} m</text>"#,
            f(bx - 4.0),
            f(by - 14.0),
            f(bar + 8.0),
            f(bx),
            f(by - 3.0),
            f(by),
            f(bx + bar),
            f(by - 3.0),
            f(bx + bar / 2.0),
            f(by - 5.0),
            label(step)
        );
        // The path and its direction.
        let path = thin(&p.path);
        let pts: Vec<(f64, f64)> = path.iter().map(|q| self.px(*q)).collect();
        let text: Vec<String> = pts
            .iter()
            .map(|(x, y)| format!("{},{}", f(*x), f(*y)))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.6" stroke-linejoin="round"><title>{}</title></polyline>"#,
            text.join(" "),
            p.color,
            escape(&format!("{} ({})", p.title, p.subtitle))
        );
        let lengths: Vec<f64> = pts
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .collect();
        let total: f64 = lengths.iter().sum();
        if total > 4.0 * SCALE * 0.2 {
            let mut k = 0;
            let mut done = 0.0;
            for n in 0..ARROWS {
                let at = total * (n as f64 + 0.5) / ARROWS as f64;
                while k + 1 < lengths.len() && done + lengths[k] < at {
                    done += lengths[k];
                    k += 1;
                }
                if lengths[k] <= 0.0 {
                    continue;
                }
                let t = ((at - done) / lengths[k]).clamp(0.0, 1.0);
                let ((ax, ay), (bx, by)) = (pts[k], pts[k + 1]);
                let _ = writeln!(
                    s,
                    r#"<polygon points="{}" fill="{}"/>"#,
                    arrowhead(
                        ax + (bx - ax) * t,
                        ay + (by - ay) * t,
                        bx - ax,
                        by - ay,
                        4.5
                    ),
                    p.color
                );
            }
        }
        for (q, kind) in &p.events {
            let (x, y) = self.px(*q);
            s.push_str(&match kind {
                EventKind::Hit => hit_symbol(x, y, p.color, "hit point"),
                EventKind::Leave => leave_symbol(x, y, p.color, "leave point"),
            });
            s.push('\n');
        }
        let (sx, sy) = self.px(self.map.start_position());
        let (tx, ty) = self.px(self.map.target_position());
        let _ = writeln!(s, "{}\n{}", start_symbol(sx, sy), target_symbol(tx, ty));
    }

    fn legend(&self, s: &mut String, y: f64, w: f64) {
        let grey = "#444";
        let items: [(&str, String); 5] = [
            ("start", start_symbol(0.0, 0.0)),
            ("target", target_symbol(0.0, 0.0)),
            (
                "hit point (path colour)",
                hit_symbol(0.0, 0.0, grey, "hit point"),
            ),
            (
                "leave point (path colour)",
                leave_symbol(0.0, 0.0, grey, "leave point"),
            ),
            (
                "direction of travel",
                format!(
                    r#"<polygon points="{}" fill="{grey}"/>"#,
                    arrowhead(0.0, 0.0, 1.0, 0.0, 5.0)
                ),
            ),
        ];
        // Widths from the text length at ~6 px per character (11 px sans-serif).
        let widths: Vec<f64> = items
            .iter()
            .map(|(t, _)| 22.0 + 6.0 * t.len() as f64 + 14.0)
            .collect();
        let total: f64 = widths.iter().sum();
        let mut x = ((w - total) / 2.0).max(8.0);
        let _ = writeln!(s, r#"<g class="legend">"#);
        for ((text, symbol), width) in items.iter().zip(&widths) {
            let _ = writeln!(
                s,
                r#"<g transform="translate({} {})">{symbol}</g><text x="{}" y="{}">{}</text>"#,
                f(x + 8.0),
                f(y + 10.0),
                f(x + 20.0),
                f(y + 14.0),
                escape(text)
            );
            x += width;
        }
        s.push_str("</g>\n");
    }
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_metres() {
        assert_eq!(tick_step(14.0), 2.0);
        assert_eq!(tick_step(5.0), 1.0);
        assert_eq!(tick_step(60.0), 10.0);
        assert_eq!(
            ticks(-7.0, 7.0, 2.0),
            vec![-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0]
        );
        assert_eq!(label(-0.0), "0");
        assert_eq!(label(2.5), "2.5");
    }

    #[test]
    fn thinning_keeps_the_ends() {
        let pts: Vec<Vec2> = (0..=100)
            .map(|k| Vec2::new(k as f64 * 0.001, 0.0))
            .collect();
        let t = thin(&pts);
        assert_eq!(t.first(), pts.first());
        assert_eq!(t.last(), pts.last());
        assert!(t.len() < 10, "{}", t.len());
    }
}
