//! # bugnav-viz: pictures of maps and runs
//!
//! Hand-written SVG: deterministic bytes (the same run gives the same file, which the
//! tests rely on), no font or rendering dependency, opens in any browser. World
//! coordinates are metres with y up; the picture flips y.
//!
//! It knows maps and trajectories, nothing of how they were produced.
//!
//! - [`Picture`]: one map with tracks and markers (`bugnav run`'s `run.svg`, whose
//!   bytes are pinned by a test);
//! - [`panels`]: small multiples for the report, one panel per run, with axes in
//!   metres, a scale bar, direction arrows and a legend of the symbols;
//! - [`pdf`]: any of these SVGs (and the report's charts) as a PDF whose text stays
//!   text, without dependencies.

#![deny(missing_docs)]

pub mod anim;
mod numbers;
pub mod panels;
pub mod pdf;
pub mod replay;

use std::fmt::Write;

use bugnav_core::geometry::double::Vec2;
use bugnav_sim::map::{Map, Wall};

/// Pixels per metre.
const SCALE: f64 = 40.0;
/// Margin around the arena, m.
const MARGIN: f64 = 0.5;
/// Height of the title band above the arena, px.
const TITLE_HEIGHT: f64 = 30.0;

/// A marked point on the trajectory (hit point, leave point, reversal, ...).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// Where.
    pub position: Vec2,
    /// What, shown in the legend and as a tooltip.
    pub label: String,
    /// SVG colour.
    pub color: &'static str,
}

/// A polyline to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// The points, in order.
    pub points: Vec<Vec2>,
    /// Legend text.
    pub label: String,
    /// SVG colour.
    pub color: &'static str,
    /// Dashed line.
    pub dashed: bool,
}

/// An SVG picture of a map with tracks and markers on it.
///
/// ```
/// use bugnav_viz::{Picture, Track};
/// use bugnav_core::geometry::double::Vec2;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let map = bugnav_sim::Map::load(path).unwrap();
/// let mut pic = Picture::new(&map, "demo");
/// pic.track(Track { points: vec![Vec2::new(-4.0, -4.0), Vec2::new(0.0, -3.0)], label: "path".into(), color: "#1f77b4", dashed: false });
/// let svg = pic.render();
/// assert!(svg.starts_with("<svg") && svg.contains("polyline"));
/// ```
#[derive(Clone, Debug)]
pub struct Picture<'a> {
    map: &'a Map,
    title: String,
    tracks: Vec<Track>,
    markers: Vec<Marker>,
}

/// A coordinate as the pictures write it: two decimals (`format!("{x:.2}")`'s text).
pub(crate) fn f(x: f64) -> String {
    let mut b = Vec::with_capacity(12);
    numbers::push_fixed2(&mut b, x);
    String::from_utf8(b).expect("ASCII digits")
}

/// Appends the `points` attribute of a polyline: `x,y` a point, two decimals each,
/// separated by spaces. In one pass into one buffer: a track of a long run has a hundred
/// thousand points, and a `String` per coordinate and per point cost more than the rest
/// of the picture.
fn push_points(s: &mut String, points: impl ExactSizeIterator<Item = (f64, f64)>) {
    let mut b = Vec::with_capacity(16 * points.len());
    for (k, (x, y)) in points.enumerate() {
        if k > 0 {
            b.push(b' ');
        }
        numbers::push_fixed2(&mut b, x);
        b.push(b',');
        numbers::push_fixed2(&mut b, y);
    }
    s.push_str(std::str::from_utf8(&b).expect("ASCII digits"));
}

/// How [`walls_svg`] draws walls.
pub(crate) struct WallStyle {
    /// Fill of a box.
    pub fill: &'static str,
    /// Outline of a box, and colour of a segment wall.
    pub stroke: &'static str,
    /// `stroke-width` of a box's outline (none: the SVG default).
    pub outline_width: Option<&'static str>,
    /// `stroke-width` of a segment wall.
    pub line_width: &'static str,
}

/// The walls of `map` as SVG: boxes as filled polygons, segments as lines, in picture
/// coordinates given by `px`. One drawing for `run.svg` and the report's panels.
pub(crate) fn walls_svg(
    s: &mut String,
    map: &Map,
    px: impl Fn(Vec2) -> (f64, f64),
    style: &WallStyle,
) {
    let outline = style
        .outline_width
        .map_or(String::new(), |w| format!(" stroke-width=\"{w}\""));
    for wall in &map.walls {
        match wall {
            Wall::Box { .. } => {
                s.push_str(r#"<polygon points=""#);
                push_points(s, wall.segments().iter().map(|seg| px(seg.a)));
                let _ = writeln!(
                    s,
                    r#"" fill="{}" stroke="{}"{outline}/>"#,
                    style.fill, style.stroke
                );
            }
            Wall::Segment { from, to } => {
                let (x1, y1) = px(Vec2::new(from[0], from[1]));
                let (x2, y2) = px(Vec2::new(to[0], to[1]));
                let _ = writeln!(
                    s,
                    r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="{}"/>"#,
                    f(x1),
                    f(y1),
                    f(x2),
                    f(y2),
                    style.stroke,
                    style.line_width
                );
            }
        }
    }
}

impl<'a> Picture<'a> {
    /// A picture of `map` with a title.
    pub fn new(map: &'a Map, title: &str) -> Self {
        Picture {
            map,
            title: title.to_string(),
            tracks: Vec::new(),
            markers: Vec::new(),
        }
    }

    /// Adds a polyline.
    pub fn track(&mut self, t: Track) -> &mut Self {
        self.tracks.push(t);
        self
    }

    /// Adds a marker.
    pub fn marker(&mut self, m: Marker) -> &mut Self {
        self.markers.push(m);
        self
    }

    fn px(&self, p: Vec2) -> (f64, f64) {
        let a = &self.map.arena;
        (
            (p.x - a.min[0] + MARGIN) * SCALE,
            (a.max[1] - p.y + MARGIN) * SCALE + TITLE_HEIGHT,
        )
    }

    fn legend(&self) -> Vec<(String, &'static str)> {
        let mut entries: Vec<(String, &'static str)> = vec![
            ("start".to_string(), "#2ca02c"),
            ("target".to_string(), "#d62728"),
        ];
        entries.extend(self.tracks.iter().map(|t| (t.label.clone(), t.color)));
        for m in &self.markers {
            let kind = m.label.split(' ').next().unwrap_or("").to_string();
            if !entries.iter().any(|(l, _)| *l == kind) {
                entries.push((kind, m.color));
            }
        }
        entries
    }

    /// The SVG document.
    pub fn render(&self) -> String {
        let a = &self.map.arena;
        let entries = self.legend();
        let w = (a.max[0] - a.min[0] + 2.0 * MARGIN) * SCALE;
        let h = (a.max[1] - a.min[1] + 2.0 * MARGIN) * SCALE
            + 30.0
            + 18.0 * entries.len() as f64
            + 10.0;
        // The tracks take most of the document: about 15 bytes a point.
        let points: usize = self.tracks.iter().map(|t| t.points.len()).sum();
        let mut s = String::with_capacity(4096 + 16 * points);
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="sans-serif" font-size="13">"#,
            f(w),
            f(h),
            f(w),
            f(h)
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="8" y="20" font-size="15">{}</text>"#,
            escape(&self.title)
        );
        let (x0, y0) = self.px(Vec2::new(a.min[0], a.max[1]));
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black" stroke-width="2"/>"#,
            f(x0),
            f(y0),
            f((a.max[0] - a.min[0]) * SCALE),
            f((a.max[1] - a.min[1]) * SCALE)
        );
        walls_svg(
            &mut s,
            self.map,
            |p| self.px(p),
            &WallStyle {
                fill: "#555",
                stroke: "#333",
                outline_width: None,
                line_width: "3",
            },
        );
        for t in &self.tracks {
            let dash = if t.dashed {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            s.push_str(r#"<polyline points=""#);
            push_points(&mut s, t.points.iter().map(|p| self.px(*p)));
            let _ = writeln!(
                s,
                r#"" fill="none" stroke="{}" stroke-width="2"{dash}><title>{}</title></polyline>"#,
                t.color,
                escape(&t.label)
            );
        }
        let (sx, sy) = self.px(self.map.start_position());
        let (tx, ty) = self.px(self.map.target_position());
        let _ = writeln!(
            s,
            r##"<circle cx="{}" cy="{}" r="6" fill="#2ca02c"><title>start</title></circle>"##,
            f(sx),
            f(sy)
        );
        let _ = writeln!(
            s,
            r##"<circle cx="{}" cy="{}" r="6" fill="#d62728"><title>target</title></circle>"##,
            f(tx),
            f(ty)
        );
        for m in &self.markers {
            let (x, y) = self.px(m.position);
            let _ = writeln!(
                s,
                r#"<circle cx="{}" cy="{}" r="5" fill="none" stroke="{}" stroke-width="2"><title>{}</title></circle>"#,
                f(x),
                f(y),
                m.color,
                escape(&m.label)
            );
        }
        let mut ly = (a.max[1] - a.min[1] + 2.0 * MARGIN) * SCALE + 30.0 + 14.0;
        for (label, color) in entries {
            let _ = writeln!(
                s,
                r#"<rect x="10" y="{}" width="14" height="6" fill="{color}"/><text x="30" y="{}">{}</text>"#,
                f(ly - 6.0),
                f(ly),
                escape(&label)
            );
            ly += 18.0;
        }
        s.push_str("</svg>\n");
        s
    }
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
