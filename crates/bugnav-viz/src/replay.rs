//! `replay.html`: one self-contained page that plays an episode back (docs/replay.md).
//!
//! The page holds the map (the SVG of [`crate::Picture`]), the episode's samples and the
//! range readings of every tick, and a small inline script that draws, at the chosen
//! tick, the robot as a disc with its heading, its rays, the estimated pose as a ghost,
//! the path so far and the hit, leave and reversal points reached by then, with the
//! controller's state and the distance to the target. Nothing is fetched: it opens from
//! a file, offline.

use std::fmt::Write as _;
use std::io::Write as _;

use bugnav_core::Range;
use bugnav_sim::episode::Sample;
use bugnav_sim::map::Map;

use crate::numbers::{push_item_i64, push_item_thousandths};
use crate::{MARGIN, Picture, SCALE, TITLE_HEIGHT, escape};

/// Most frames a replay holds, and most readings (frames x rays): longer episodes keep
/// every k-th tick (k doubling as the run goes on), and every tick with an event, so that
/// a replay stays a few MB. Runs of up to an hour at 10 Hz on the paper's robot keep every
/// tick; the 120-ray ring, twelve minutes.
pub const MAX_REPLAY_FRAMES: usize = 36_001;
/// See [`MAX_REPLAY_FRAMES`].
pub const MAX_REPLAY_READINGS: usize = MAX_REPLAY_FRAMES * 24;

/// A reading that is out of range (nothing within 2 m).
pub(crate) const NOTHING: i32 = -1;
/// No reading at all this tick (the final row, after the run).
pub(crate) const NO_READING: i32 = -2;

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
    /// The kept frames' readings, `ray_angles.len()` a frame, mm ([`NOTHING`],
    /// [`NO_READING`]).
    pub(crate) rays: Vec<i32>,
    /// The last sample and its readings, if not kept (a replay always ends at the end).
    pub(crate) last: Option<Sample>,
    pub(crate) last_rays: Vec<i32>,
}

impl Replay {
    /// A replay of an episode by a robot whose rays point at `ray_angles` (rad, robot
    /// frame) from a body of `body_radius` m, at `tick_rate` Hz.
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
    /// let html = replay.render(&world.map, "wf in room_box");
    /// assert!(html.starts_with("<!DOCTYPE html>") && html.contains("\"ticks\":[0,1,2"));
    /// ```
    pub fn new(ray_angles: &[f64], body_radius: f64, tick_rate: f64) -> Self {
        Replay {
            stride: 1,
            ray_angles: ray_angles.to_vec(),
            body_radius,
            tick_rate,
            ..Replay::default()
        }
    }

    /// Most frames for this robot's number of rays.
    fn frame_limit(&self) -> usize {
        (MAX_REPLAY_READINGS / self.ray_angles.len().max(1)).clamp(200, MAX_REPLAY_FRAMES)
    }

    fn readings_into(out: &mut Vec<i32>, n: usize, seen: &[Range]) {
        out.extend((0..n).map(|j| match seen.get(j) {
            Some(Range::Hit(d)) => (d * 1000.0).round() as i32,
            Some(Range::OutOfRange) => NOTHING,
            None => NO_READING,
        }));
    }

    fn keep(&mut self, s: &Sample) {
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
    }

    /// Halves the frames kept so far (every other one, and every one with an event), and
    /// keeps every `2 stride`-th tick from now on.
    fn thin_out(&mut self) {
        let n = self.ray_angles.len();
        let (mut frames, mut rays) = (Vec::new(), Vec::new());
        for (k, f) in self.frames.iter().enumerate() {
            if k % 2 == 0 || f.3 != 0 || k + 1 == self.frames.len() {
                frames.push(*f);
                rays.extend_from_slice(&self.rays[k * n..(k + 1) * n]);
            }
        }
        (self.frames, self.rays) = (frames, rays);
        self.stride *= 2;
    }

    /// Adds the next sample and the readings the controller saw with it.
    pub fn add(&mut self, s: &Sample, seen: &[Range]) {
        let n = self.ray_angles.len();
        // Events are never thinned out: a tick with one is kept whatever the stride.
        if self.seen.is_multiple_of(self.stride) || s.events.any() {
            self.keep(s);
            Self::readings_into(&mut self.rays, n, seen);
            self.last = None;
            if self.frames.len() > self.frame_limit() {
                self.thin_out();
            }
        } else {
            self.last = Some(*s);
            self.last_rays.clear();
            Self::readings_into(&mut self.last_rays, n, seen);
        }
        self.seen += 1;
    }

    /// Keeps the last sample if it was not kept: a replay always ends at the run's end.
    pub(crate) fn flush(&mut self) {
        if let Some(s) = self.last.take() {
            self.keep(&s);
            self.rays.extend_from_slice(&self.last_rays);
        }
    }

    /// The page: the map, the data and the player.
    pub fn render(&mut self, map: &Map, title: &str) -> String {
        let data = self.data_json(map, title);
        let svg = Picture::new(map, title).render();
        fill(
            PAGE,
            &[
                ("{{TITLE}}", &escape(title)),
                ("{{SVG}}", &svg),
                ("{{DATA}}", &data),
            ],
        )
    }

    /// The episode as the player's JSON object: the arena, the picture's transform, the
    /// ray directions, the state names and, per kept tick, the pose, the estimate, the
    /// perceived range, the state, the events and the readings (mm, -1 for none). The
    /// browser simulator hands the same object to the same drawing code.
    pub fn data_json(&mut self, map: &Map, title: &str) -> String {
        self.flush();
        let a = &map.arena;
        let target = map.target_position();
        // About 8 bytes a number: 7 numbers and the readings a frame. Bytes, checked as
        // UTF-8 once at the end (see `crate::numbers`).
        let mut data = Vec::with_capacity(1024 + 8 * (7 * self.frames.len() + self.rays.len()));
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
        push_list(&mut data, &self.ray_angles, |v, first, x| {
            if !first {
                v.push(b',');
            }
            let _ = write!(v, "{x:.5}");
        });
        data.extend_from_slice(b",\"states\":");
        push_list(&mut data, &self.states, |v, first, s| {
            if !first {
                v.push(b',');
            }
            v.extend_from_slice(json_string(s).as_bytes());
        });
        data.extend_from_slice(b",\"ticks\":");
        push_list(&mut data, &self.frames, |v, first, f| {
            push_item_i64(v, first, i64::from(f.0))
        });
        for (k, name) in ["x", "y", "h", "ex", "ey", "d"].iter().enumerate() {
            let _ = write!(data, ",\"{name}\":");
            push_list(&mut data, &self.frames, |v, first, f| {
                push_item_thousandths(v, first, f.1[k])
            });
        }
        data.extend_from_slice(b",\"s\":");
        push_list(&mut data, &self.frames, |v, first, f| {
            push_item_i64(v, first, f.2 as i64)
        });
        data.extend_from_slice(b",\"e\":");
        push_list(&mut data, &self.frames, |v, first, f| {
            push_item_i64(v, first, i64::from(f.3))
        });
        data.extend_from_slice(b",\"r\":");
        push_list(&mut data, &self.rays, |v, first, r| {
            push_item_i64(v, first, i64::from(*r))
        });
        data.push(b'}');
        String::from_utf8(data).expect("JSON text is UTF-8")
    }
}

/// Appends `items` as a JSON array, each written by `each` straight into `out` (told
/// whether it is the first, which has no `,` before it): the replay's arrays hold tens of
/// thousands of numbers, and a `String` per number cost more than writing them.
fn push_list<T>(out: &mut Vec<u8>, items: &[T], mut each: impl FnMut(&mut Vec<u8>, bool, &T)) {
    out.push(b'[');
    for (k, x) in items.iter().enumerate() {
        each(out, k == 0, x);
    }
    out.push(b']');
}

/// `template` with each placeholder replaced once, in one pass: what is put in is never
/// searched again (a title holding `{{DATA}}` stays text).
pub fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some((at, key, value)) = values
        .iter()
        .filter_map(|(k, v)| rest.find(k).map(|at| (at, *k, *v)))
        .min_by_key(|x| x.0)
    {
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + key.len()..];
    }
    out.push_str(rest);
    out
}

/// A JSON string literal safe inside an HTML `<script>`: `<`, `>` and `&` are written
/// as `\u003c`, `\u003e`, `\u0026`, so no text ends or comments the script.
pub fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' | '>' | '&' => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use bugnav_core::sensors::double::RAY_ANGLES;
    use bugnav_core::{Events, Twist};
    use bugnav_sim::robot::Pose;

    fn sample(tick: u32, hit: bool) -> Sample {
        Sample {
            tick,
            time: f64::from(tick) / 10.0,
            pose: Pose {
                position: Vec2::new(f64::from(tick) * 1e-4, 0.0),
                heading: 0.0,
            },
            estimate: Vec2::ZERO,
            range: 1.0,
            events: Events {
                hit,
                ..Events::NONE
            },
            state: "forward",
            cmd: Twist::STOP,
            blocked: false,
        }
    }

    use bugnav_core::geometry::double::Vec2;

    /// A long run keeps at most the frame limit, every event and its last tick, whatever
    /// its length; a short one keeps every tick.
    #[test]
    fn long_runs_are_thinned_and_keep_their_events_and_end() {
        let rays = [Range::Hit(1.0); 24];
        for ticks in [600u32, 36_000, 250_000] {
            let mut r = Replay::new(&RAY_ANGLES, 0.085, 10.0);
            for t in 0..=ticks {
                r.add(
                    &sample(t, t % 9_999 == 7),
                    if t < ticks { &rays } else { &[] },
                );
            }
            r.flush();
            assert!(
                r.frames.len() <= MAX_REPLAY_FRAMES + 1,
                "{ticks}: {}",
                r.frames.len()
            );
            assert_eq!(r.rays.len(), r.frames.len() * 24);
            if ticks <= 36_000 {
                assert_eq!(r.frames.len() as u32, ticks + 1, "every tick of {ticks}");
            }
            assert_eq!(r.frames.last().unwrap().0, ticks, "the last tick");
            let events = r.frames.iter().filter(|f| f.3 != 0).count();
            assert_eq!(
                events as u32,
                (0..=ticks).filter(|t| t % 9_999 == 7).count() as u32
            );
            assert!(
                r.frames.windows(2).all(|w| w[0].0 < w[1].0),
                "ticks in order"
            );
            // The final row has no readings; the others read 1 m.
            assert!(r.rays[r.rays.len() - 24..].iter().all(|&v| v == NO_READING));
            assert_eq!(r.rays[0], 1000);
        }
    }

    #[test]
    fn text_put_into_the_page_is_never_read_as_markup_or_a_placeholder() {
        assert_eq!(
            fill("a{{X}}b{{Y}}c", &[("{{X}}", "{{Y}}"), ("{{Y}}", "2")]),
            "a{{Y}}b2c"
        );
        let s = json_string("</script><!--<script> & \"q\"\n");
        assert!(
            !s.contains('<') && !s.contains('>') && !s.contains('&'),
            "{s}"
        );
        let back: String = serde_json_like(&s);
        assert_eq!(back, "</script><!--<script> & \"q\"\n");
    }

    /// Reads back the JSON string literals `json_string` writes.
    fn serde_json_like(s: &str) -> String {
        let inner = &s[1..s.len() - 1];
        let mut out = String::new();
        let mut chars = inner.chars();
        while let Some(c) = chars.next() {
            if c != '\\' {
                out.push(c);
                continue;
            }
            match chars.next().unwrap() {
                'u' => {
                    let hex: String = (&mut chars).take(4).collect();
                    out.push(char::from_u32(u32::from_str_radix(&hex, 16).unwrap()).unwrap());
                }
                c => out.push(c),
            }
        }
        out
    }
}
