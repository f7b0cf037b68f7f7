//! `replay.html`: one self-contained page that plays an episode back (docs/replay.md).
//!
//! The page holds the map (the SVG of [`crate::Picture`]), the episode's samples and the
//! range readings of every tick, and a small inline script that draws, at the chosen
//! tick, the robot as a disc with its heading, its rays, the estimated pose as a ghost,
//! the path so far and the hit, leave and reversal points reached by then, with the
//! controller's state and the distance to the target. Nothing is fetched: it opens from
//! a file, offline.

use std::fmt::Write;

use bugnav_core::Range;
use bugnav_sim::episode::Sample;
use bugnav_sim::map::Map;

use crate::{MARGIN, Picture, SCALE, TITLE_HEIGHT, escape};

/// Most ticks a replay holds: longer episodes keep every k-th tick (and the last), so that
/// a replay of a 10^7-tick run stays a few MB. Runs up to this long (an hour at 10 Hz)
/// keep every tick.
pub const MAX_REPLAY_FRAMES: u64 = 36_000;

/// An episode's samples and readings, gathered as they come, for [`Replay::render`].
#[derive(Clone, Debug, Default)]
pub struct Replay {
    pub(crate) stride: u64,
    pub(crate) seen: u64,
    pub(crate) ray_angles: Vec<f64>,
    pub(crate) body_radius: f64,
    pub(crate) tick_rate: f64,
    pub(crate) states: Vec<&'static str>,
    /// Per kept frame: tick, x, y, heading, est_x, est_y, perceived range, state index,
    /// events (bits: 1 hit, 2 leave, 4 reversal).
    pub(crate) frames: Vec<(u32, [f64; 6], usize, u8)>,
    /// The kept frames' readings, `ray_angles.len()` a frame, mm (-1: nothing read).
    pub(crate) rays: Vec<i32>,
    /// The last sample and readings, if not kept (the end of the run is always shown).
    pub(crate) last: Option<(Sample, Vec<i32>)>,
}

impl Replay {
    /// A replay of an episode of at most `samples` samples by a robot whose rays point at
    /// `ray_angles` (rad, robot frame) from a body of `body_radius` m, at `tick_rate` Hz.
    ///
    /// ```
    /// use bugnav_sim::{Map, World, episode::{run_episode_seen, EpisodeConfig}};
    /// use bugnav_core::{algorithms::wf::WallFollowOnly, sensors::RAY_ANGLES};
    /// use bugnav_viz::replay::Replay;
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let world = World::new(Map::load(path).unwrap());
    /// let cfg = EpisodeConfig { time_limit: 5.0, record_trajectory: false, ..EpisodeConfig::default() };
    /// let mut replay = Replay::new(&RAY_ANGLES, 0.085, 10.0, 51);
    /// run_episode_seen(&world, &mut WallFollowOnly::as_run(0), &cfg, &mut |s, r| replay.add(s, r));
    /// let html = replay.render(&world.map, "wf in room_box");
    /// assert!(html.starts_with("<!DOCTYPE html>") && html.contains("\"ticks\":[0,1,2"));
    /// ```
    pub fn new(ray_angles: &[f64], body_radius: f64, tick_rate: f64, samples: u64) -> Self {
        let stride = samples.div_ceil(MAX_REPLAY_FRAMES).max(1);
        Replay {
            stride,
            ray_angles: ray_angles.to_vec(),
            body_radius,
            tick_rate,
            ..Replay::default()
        }
    }

    fn readings(&self, seen: &[Range]) -> Vec<i32> {
        (0..self.ray_angles.len())
            .map(|j| match seen.get(j) {
                Some(Range::Hit(d)) => (d * 1000.0).round() as i32,
                _ => -1,
            })
            .collect()
    }

    fn keep(&mut self, s: &Sample, readings: Vec<i32>) {
        let state = match self.states.iter().position(|x| *x == s.state) {
            Some(k) => k,
            None => {
                self.states.push(s.state);
                self.states.len() - 1
            }
        };
        let e = &s.events;
        let events = u8::from(e.hit) | u8::from(e.leave) << 1 | u8::from(e.reversal) << 2;
        let p = s.pose.position;
        self.frames.push((
            s.tick,
            [
                p.x,
                p.y,
                s.pose.heading,
                s.estimate.x,
                s.estimate.y,
                s.range,
            ],
            state,
            events,
        ));
        self.rays.extend(readings);
    }

    /// Adds the next sample and the readings the controller saw with it.
    pub fn add(&mut self, s: &Sample, seen: &[Range]) {
        let readings = self.readings(seen);
        // Events are never thinned out: a tick with one is kept whatever the stride.
        if self.seen.is_multiple_of(self.stride) || s.events.any() {
            self.keep(s, readings);
            self.last = None;
        } else {
            self.last = Some((*s, readings));
        }
        self.seen += 1;
    }

    /// Keeps the last sample if it was not kept: a replay always ends at the run's end.
    pub(crate) fn flush(&mut self) {
        if let Some((s, readings)) = self.last.take() {
            self.keep(&s, readings);
        }
    }

    /// The page: the map, the data and the player.
    pub fn render(&mut self, map: &Map, title: &str) -> String {
        let data = self.data_json(map, title);
        let svg = Picture::new(map, title).render();
        PAGE.replace("{{TITLE}}", &escape(title))
            .replace("{{SVG}}", &svg)
            .replace("{{DATA}}", &data.replace("</", "<\\/"))
    }

    /// The episode as the player's JSON object: the arena, the picture's transform, the
    /// ray directions, the state names and, per kept tick, the pose, the estimate, the
    /// perceived range, the state, the events and the readings (mm, -1 for none). The
    /// browser simulator hands the same object to the same drawing code.
    pub fn data_json(&mut self, map: &Map, title: &str) -> String {
        self.flush();
        let a = &map.arena;
        let target = map.target_position();
        let mut data = String::new();
        let nums = |v: &mut String, xs: &mut dyn Iterator<Item = String>| {
            v.push('[');
            for (k, x) in xs.enumerate() {
                if k > 0 {
                    v.push(',');
                }
                v.push_str(&x);
            }
            v.push(']');
        };
        let _ = write!(
            data,
            "{{\"title\":{},\"arena\":[{},{},{},{}],\"scale\":{SCALE},\"margin\":{MARGIN},\"top\":{TITLE_HEIGHT},\"radius\":{},\"rate\":{},\"target\":[{},{}],\"angles\":",
            json_string(title),
            a.min[0],
            a.min[1],
            a.max[0],
            a.max[1],
            self.body_radius,
            self.tick_rate,
            target.x,
            target.y
        );
        nums(
            &mut data,
            &mut self.ray_angles.iter().map(|x| format!("{x:.5}")),
        );
        data.push_str(",\"states\":");
        nums(&mut data, &mut self.states.iter().map(|s| json_string(s)));
        data.push_str(",\"ticks\":");
        nums(&mut data, &mut self.frames.iter().map(|f| f.0.to_string()));
        for (k, name) in ["x", "y", "h", "ex", "ey", "d"].iter().enumerate() {
            let _ = write!(data, ",\"{name}\":");
            nums(
                &mut data,
                &mut self.frames.iter().map(|f| compact(f.1[k], 1000.0)),
            );
        }
        data.push_str(",\"s\":");
        nums(&mut data, &mut self.frames.iter().map(|f| f.2.to_string()));
        data.push_str(",\"e\":");
        nums(&mut data, &mut self.frames.iter().map(|f| f.3.to_string()));
        data.push_str(",\"r\":");
        nums(&mut data, &mut self.rays.iter().map(|r| r.to_string()));
        data.push('}');
        data
    }
}

/// `x` rounded to 1/`per` (mm for metres), as short as it prints.
fn compact(x: f64, per: f64) -> String {
    let r = (x * per).round() / per;
    if r == 0.0 { "0".into() } else { format!("{r}") }
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

const PAGE: &str = include_str!("replay.html");
