//! An animated GIF of a run, for slides (`bugnav run --gif FILE`, docs/replay.md): the
//! replay's frames drawn into a small palette image, with no system library.
//!
//! A tiny rasteriser is enough for what is drawn: filled convex polygons (walls), thick
//! lines (segment walls, rays, the path) and discs (the robot, its estimate, events).

use bugnav_core::geometry::double::Vec2;
use bugnav_sim::map::{Map, Wall};

use crate::replay::{NO_READING, NOTHING, Replay};

/// Most frames of an animation: longer runs show every k-th tick.
pub const MAX_GIF_FRAMES: usize = 300;
/// Longest side of the animation, px.
const SIDE: f64 = 480.0;
/// Margin around the arena, m.
const MARGIN: f64 = 0.3;

/// The palette (RGB), in the order of [`Ink`].
const PALETTE: [[u8; 3]; 12] = [
    [255, 255, 255], // paper
    [85, 85, 85],    // wall
    [0, 0, 0],       // arena border
    [150, 150, 150], // path
    [31, 119, 180],  // robot
    [255, 127, 14],  // estimate
    [227, 119, 194], // ray that reads a wall
    [207, 227, 243], // ray that reads nothing
    [44, 160, 44],   // start, leave points
    [214, 39, 40],   // target, hit points
    [148, 103, 189], // reversal points
    [255, 255, 255], // heading mark
];

#[derive(Clone, Copy)]
#[repr(u8)]
enum Ink {
    Paper = 0,
    Wall = 1,
    Border = 2,
    Path = 3,
    Robot = 4,
    Estimate = 5,
    RayHit = 6,
    RayFree = 7,
    Green = 8,
    Red = 9,
    Purple = 10,
    Heading = 11,
}

/// An indexed image and the world-to-pixel transform.
#[derive(Clone)]
struct Canvas {
    w: usize,
    h: usize,
    px: Vec<u8>,
    scale: f64,
    x0: f64,
    y1: f64,
}

impl Canvas {
    fn new(map: &Map) -> Canvas {
        let a = &map.arena;
        let (ww, wh) = (
            a.max[0] - a.min[0] + 2.0 * MARGIN,
            a.max[1] - a.min[1] + 2.0 * MARGIN,
        );
        let scale = SIDE / ww.max(wh);
        let (w, h) = ((ww * scale).ceil() as usize, (wh * scale).ceil() as usize);
        Canvas {
            w,
            h,
            px: vec![Ink::Paper as u8; w * h],
            scale,
            x0: a.min[0] - MARGIN,
            y1: a.max[1] + MARGIN,
        }
    }

    fn to_px(&self, p: Vec2) -> (f64, f64) {
        ((p.x - self.x0) * self.scale, (self.y1 - p.y) * self.scale)
    }

    fn set(&mut self, x: i64, y: i64, ink: Ink) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = ink as u8;
        }
    }

    /// A disc of `r` px around the pixel point (`cx`, `cy`).
    fn dot(&mut self, cx: f64, cy: f64, r: f64, ink: Ink) {
        for y in (cy - r).floor() as i64..=(cy + r).ceil() as i64 {
            for x in (cx - r).floor() as i64..=(cx + r).ceil() as i64 {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.set(x, y, ink);
                }
            }
        }
    }

    /// A disc of `r` px around the world point `c`.
    fn disc(&mut self, c: Vec2, r: f64, ink: Ink) {
        let (cx, cy) = self.to_px(c);
        self.dot(cx, cy, r.max(0.7), ink);
    }

    /// A ring of radius `r` px, `width` px wide.
    fn ring(&mut self, c: Vec2, r: f64, width: f64, ink: Ink) {
        let (cx, cy) = self.to_px(c);
        let outer = r + width / 2.0;
        for y in (cy - outer).floor() as i64..=(cy + outer).ceil() as i64 {
            for x in (cx - outer).floor() as i64..=(cx + outer).ceil() as i64 {
                let d = ((x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2)).sqrt();
                if (d - r).abs() <= width / 2.0 {
                    self.set(x, y, ink);
                }
            }
        }
    }

    /// A line between world points, `width` px wide (a row of discs at each pixel step).
    fn line(&mut self, a: Vec2, b: Vec2, width: f64, ink: Ink) {
        let (ax, ay) = self.to_px(a);
        let (bx, by) = self.to_px(b);
        let steps = (bx - ax).abs().max((by - ay).abs()).ceil().max(1.0) as usize;
        let r = width / 2.0;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let (x, y) = (ax + (bx - ax) * t, ay + (by - ay) * t);
            if r <= 0.5 {
                self.set(x.floor() as i64, y.floor() as i64, ink);
            } else {
                self.dot(x, y, r, ink);
            }
        }
    }

    /// A filled convex polygon of world points.
    fn polygon(&mut self, pts: &[Vec2], ink: Ink) {
        let p: Vec<(f64, f64)> = pts.iter().map(|q| self.to_px(*q)).collect();
        let (lo, hi) = p
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                (lo.min(q.1), hi.max(q.1))
            });
        for y in lo.floor() as i64..=hi.ceil() as i64 {
            let yc = y as f64 + 0.5;
            let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..p.len() {
                let (a, b) = (p[k], p[(k + 1) % p.len()]);
                if (a.1 <= yc && b.1 > yc) || (b.1 <= yc && a.1 > yc) {
                    let x = a.0 + (yc - a.1) / (b.1 - a.1) * (b.0 - a.0);
                    x_lo = x_lo.min(x);
                    x_hi = x_hi.max(x);
                }
            }
            if x_lo <= x_hi {
                for x in x_lo.round() as i64..x_hi.round() as i64 {
                    self.set(x, y, ink);
                }
            }
        }
    }

    /// The map: border, walls, start and target.
    fn map(&mut self, map: &Map) {
        let a = &map.arena;
        let corners = [
            Vec2::new(a.min[0], a.min[1]),
            Vec2::new(a.max[0], a.min[1]),
            Vec2::new(a.max[0], a.max[1]),
            Vec2::new(a.min[0], a.max[1]),
        ];
        for k in 0..4 {
            self.line(corners[k], corners[(k + 1) % 4], 2.0, Ink::Border);
        }
        for wall in &map.walls {
            match wall {
                Wall::Box { .. } => {
                    let pts: Vec<Vec2> = wall.segments().iter().map(|s| s.a).collect();
                    self.polygon(&pts, Ink::Wall);
                }
                Wall::Segment { from, to } => {
                    let (f, t) = (Vec2::new(from[0], from[1]), Vec2::new(to[0], to[1]));
                    self.line(f, t, 3.0, Ink::Wall);
                }
            }
        }
        self.disc(map.start_position(), 5.0, Ink::Green);
        self.disc(map.target_position(), 5.0, Ink::Red);
    }
}

impl Replay {
    /// The run as an animated GIF: at most [`MAX_GIF_FRAMES`] frames at the run's own
    /// pace (each shows the robot with its heading and rays, its estimate, the path so far
    /// and the events reached by then), looping.
    ///
    /// ```
    /// use bugnav_sim::{Map, World, episode::{run_episode_seen, EpisodeConfig}};
    /// use bugnav_core::{algorithms::wf::WallFollowOnly, sensors::double::RAY_ANGLES};
    /// use bugnav_viz::replay::Replay;
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let world = World::new(Map::load(path).unwrap());
    /// let cfg = EpisodeConfig { time_limit: 5.0, record_trajectory: false, ..EpisodeConfig::default() };
    /// let mut replay = Replay::new(&RAY_ANGLES, 0.085, 10.0);
    /// run_episode_seen(&world, &mut WallFollowOnly::as_run(0), &cfg, &mut |s, r| replay.add(s, r));
    /// let gif = replay.gif(&world.map).unwrap();
    /// assert!(gif.starts_with(b"GIF89a"));
    /// ```
    pub fn gif(&mut self, map: &Map) -> Result<Vec<u8>, gif::EncodingError> {
        self.flush();
        let mut trail = Canvas::new(map);
        trail.map(map);
        let palette: Vec<u8> = PALETTE.iter().flatten().copied().collect();
        let mut out = Vec::new();
        {
            let mut enc = gif::Encoder::new(&mut out, trail.w as u16, trail.h as u16, &palette)?;
            enc.set_repeat(gif::Repeat::Infinite)?;
            let n = self.frames.len();
            let every = n.div_ceil(MAX_GIF_FRAMES).max(1);
            let nr = self.ray_angles.len();
            let radius = (self.body_radius * trail.scale).max(3.0);
            let mut drawn = 0; // frames whose path and events are on the trail
            if n == 0 {
                return Ok(Vec::new());
            }
            let mut shown: Vec<usize> = (0..n).step_by(every).collect();
            if shown.last() != Some(&(n - 1)) {
                shown.push(n - 1);
            }
            for (k, &i) in shown.iter().enumerate() {
                while drawn <= i {
                    let (_, f, _, events) = self.frames[drawn];
                    let p = Vec2::new(f[0], f[1]);
                    if drawn > 0 {
                        let q = self.frames[drawn - 1].1;
                        trail.line(Vec2::new(q[0], q[1]), p, 2.0, Ink::Path);
                    }
                    for (bit, ink) in [(1, Ink::Red), (2, Ink::Green), (4, Ink::Purple)] {
                        if events & bit != 0 {
                            trail.ring(p, 6.0, 2.0, ink);
                        }
                    }
                    drawn += 1;
                }
                let mut c = trail.clone();
                let (tick, f, _, _) = self.frames[i];
                let (p, h) = (Vec2::new(f[0], f[1]), f[2]);
                for j in 0..nr {
                    let r = self.rays[i * nr + j];
                    if r == NO_READING {
                        continue; // the final row: no reading to draw
                    }
                    let a = h + self.ray_angles[j];
                    let dir = Vec2::new(a.cos(), a.sin());
                    let o = p + dir * self.body_radius;
                    let (len, ink) = if r == NOTHING {
                        (2.0, Ink::RayFree)
                    } else {
                        (f64::from(r) / 1000.0, Ink::RayHit)
                    };
                    c.line(o, o + dir * len, 0.0, ink);
                }
                c.ring(Vec2::new(f[3], f[4]), radius, 1.5, Ink::Estimate);
                c.disc(p, radius, Ink::Robot);
                c.line(
                    p,
                    p + Vec2::new(h.cos(), h.sin()) * (1.5 * radius / c.scale),
                    1.0,
                    Ink::Heading,
                );
                let next = shown.get(k + 1).map_or(tick, |&j| self.frames[j].0);
                let ticks = f64::from(next.saturating_sub(tick).max(1));
                // GIF delays are in hundredths of a second; the last frame holds 2 s.
                let delay = if k + 1 == shown.len() {
                    200
                } else {
                    (ticks * 100.0 / self.tick_rate)
                        .round()
                        .clamp(2.0, 65_535.0) as u16
                };
                let frame = gif::Frame {
                    width: c.w as u16,
                    height: c.h as u16,
                    delay,
                    buffer: std::borrow::Cow::Borrowed(&c.px),
                    ..gif::Frame::default()
                };
                enc.write_frame(&frame)?;
            }
        }
        Ok(out)
    }
}
