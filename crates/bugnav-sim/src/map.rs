//! bugnav's native map format (TOML), and its validation.
//!
//! A map is an arena, a start pose, a target, and walls. Every length is in metres,
//! every angle in radians (anticlockwise from +x). Example:
//!
//! ```toml
//! name = "room with one box"
//!
//! [arena]            # the arena's edges are walls
//! min = [-5.0, -5.0]
//! max = [5.0, 5.0]
//!
//! [start]
//! position = [-4.0, -4.0]
//! heading = 0.0      # optional, default 0
//!
//! [target]
//! position = [4.0, 4.0]
//! radius = 0.085     # optional: the target is a FootBot "tower" that sensors and
//!                    # the robot run into; 0 makes it a mere point
//!
//! [[walls]]
//! type = "box"       # a rectangle of `size`, centred, turned by `angle`
//! center = [0.0, 0.0]
//! size = [2.0, 1.0]
//! angle = 0.3        # optional, default 0
//!
//! [[walls]]
//! type = "segment"   # an infinitely thin wall
//! from = [2.0, -3.0]
//! to = [3.0, -1.0]
//! ```
//!
//! Unknown keys are errors, so that a typo never silently changes an experiment.
//! [`Map::load`] reports any problem as one line naming the file.
//!
//! Sizes are bounded, so that a typo cannot exhaust the memory: every coordinate within
//! +-[`MAX_COORDINATE`] m, box sides up to [`MAX_WALL_SIZE`], at most [`MAX_WALLS`] walls,
//! and map files of at most [`MAX_MAP_FILE_BYTES`] that must be regular files.

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::geometry::{Segment, Vec2};

/// The radius of the ARGoS FootBot, used for the robot and the target tower, m.
pub const FOOTBOT_RADIUS: f64 = 0.085036758;

/// Largest absolute value of any map coordinate (arena corners, start, target, wall
/// centres and ends), m. 100 km is far beyond any indoor map (the paper's are 14 m wide)
/// yet small enough that a FootBot radius is still resolved exactly by an `f64` there,
/// and that the simulator's collision grid stays small (see [`crate::world`]).
pub const MAX_COORDINATE: f64 = 1e5;

/// Largest side of a box wall, m: twice [`MAX_COORDINATE`], so that a box never needs to
/// be larger than the largest allowed arena.
pub const MAX_WALL_SIZE: f64 = 2.0 * MAX_COORDINATE;

/// Most walls a map may have. Generated maps have about 100 and a raster of a large
/// building tens of thousands; the limit keeps the memory of the parsed map and of its
/// collision grid below a few hundred MB.
pub const MAX_WALLS: usize = 200_000;

/// Largest native map file, bytes (32 MiB: a map of [`MAX_WALLS`] boxes takes about 20 MB).
/// Checked before the file is read, so that a wrong path (a device, a huge log) fails at
/// once instead of filling the memory.
pub const MAX_MAP_FILE_BYTES: u64 = 32 << 20;

/// An error in a map file: always names the file and what is wrong, on one line.
#[derive(Debug, Error)]
#[error("{origin}: {message}")]
pub struct MapError {
    /// The file (or other origin) of the map.
    pub origin: String,
    /// What is wrong.
    pub message: String,
}

impl MapError {
    fn new(origin: &str, message: impl Into<String>) -> Self {
        MapError {
            origin: origin.to_string(),
            message: message.into(),
        }
    }
}

/// The arena: an axis-aligned rectangle whose edges are walls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arena {
    /// Lower-left corner.
    pub min: [f64; 2],
    /// Upper-right corner.
    pub max: [f64; 2],
}

/// Where and how the robot starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    /// Position of the robot's centre.
    pub position: [f64; 2],
    /// Heading, rad.
    #[serde(default)]
    pub heading: f64,
}

/// The target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Position of the target's centre.
    pub position: [f64; 2],
    /// Radius of the physical target (sensed and collided with), m.
    #[serde(default = "default_target_radius")]
    pub radius: f64,
}

fn default_target_radius() -> f64 {
    FOOTBOT_RADIUS
}

/// One wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Wall {
    /// A rectangle of `size` (width along its own x, height along its y), centred on
    /// `center`, turned by `angle`.
    Box {
        /// Centre.
        center: [f64; 2],
        /// Full width and height.
        size: [f64; 2],
        /// Rotation, rad.
        #[serde(default)]
        angle: f64,
    },
    /// A thin wall from `from` to `to`.
    Segment {
        /// One end.
        from: [f64; 2],
        /// The other end.
        to: [f64; 2],
    },
}

/// A map as stored in a file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Map {
    /// A human-readable name.
    #[serde(default)]
    pub name: String,
    /// Free text: where the map comes from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The arena.
    pub arena: Arena,
    /// The start pose.
    pub start: Start,
    /// The target.
    pub target: Target,
    /// The walls.
    #[serde(default)]
    pub walls: Vec<Wall>,
}

fn v(p: [f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

impl Wall {
    /// The wall's outline as segments.
    pub fn segments(&self) -> Vec<Segment> {
        match *self {
            Wall::Segment { from, to } => vec![Segment::new(v(from), v(to))],
            Wall::Box {
                center,
                size,
                angle,
            } => {
                let c = v(center);
                let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
                let corners = [
                    Vec2::new(-hx, -hy),
                    Vec2::new(hx, -hy),
                    Vec2::new(hx, hy),
                    Vec2::new(-hx, hy),
                ]
                .map(|p| c + p.rotated(angle));
                (0..4)
                    .map(|i| Segment::new(corners[i], corners[(i + 1) % 4]))
                    .collect()
            }
        }
    }

    /// True when `p` lies inside the (closed) wall; segments have no inside.
    pub fn contains(&self, p: Vec2) -> bool {
        match *self {
            Wall::Segment { .. } => false,
            Wall::Box {
                center,
                size,
                angle,
            } => {
                let q = (p - v(center)).rotated(-angle);
                q.x.abs() <= size[0] / 2.0 && q.y.abs() <= size[1] / 2.0
            }
        }
    }

    fn numbers(&self) -> Vec<f64> {
        match *self {
            Wall::Box {
                center,
                size,
                angle,
            } => vec![center[0], center[1], size[0], size[1], angle],
            Wall::Segment { from, to } => vec![from[0], from[1], to[0], to[1]],
        }
    }
}

/// Reads a whole file of at most `max` bytes that must be a regular file (never a device
/// or a FIFO, which could block or never end); `what` names it in the message.
fn read_capped(path: &Path, max: u64, what: &str) -> Result<Vec<u8>, String> {
    use std::io::Read as _;
    let check = |m: &std::fs::Metadata| {
        if !m.is_file() {
            return Err(format!(
                "cannot read: not a regular file; a {what} must be a regular file"
            ));
        }
        if m.len() > max {
            return Err(format!(
                "cannot read: the file is {} bytes, more than the limit of {max} bytes for a {what}",
                m.len()
            ));
        }
        Ok(())
    };
    // Checked before opening, as opening a FIFO would wait for a writer.
    check(&std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?)?;
    let f = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    check(&f.metadata().map_err(|e| format!("cannot read: {e}"))?)?;
    let mut bytes = Vec::new();
    // One byte more than allowed: a file that grew since it was checked is caught too.
    f.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > max {
        return Err(format!(
            "cannot read: the file is more than the limit of {max} bytes for a {what}"
        ));
    }
    Ok(bytes)
}

/// A number for one-line messages: as Rust writes it between 10^-6 and 10^15, else in
/// scientific notation (1e300 written out has 301 digits).
fn compact(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-6..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Converts a TOML error to one line: "line L, column C: message" (shared by every
/// TOML file bugnav reads).
pub fn toml_error_line(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("line {line}, column {col}: {msg}")
        }
        None => msg,
    }
}

impl Map {
    /// Reads and validates a map file.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let map = bugnav_sim::Map::load(path).unwrap();
    /// assert!(!map.walls.is_empty());
    /// assert!(bugnav_sim::Map::load("/no/such/map.toml").is_err());
    /// ```
    pub fn load(path: impl AsRef<Path>) -> Result<Map, MapError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let bytes = read_capped(path, MAX_MAP_FILE_BYTES, "map file")
            .map_err(|m| MapError::new(&origin, m))?;
        let text = String::from_utf8(bytes)
            .map_err(|e| MapError::new(&origin, format!("cannot read: not UTF-8 text ({e})")))?;
        Map::from_toml(&text, &origin)
    }

    /// Parses and validates a map from TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Map, MapError> {
        let map: Map =
            toml::from_str(text).map_err(|e| MapError::new(origin, toml_error_line(text, &e)))?;
        map.validate(origin)?;
        Ok(map)
    }

    /// The map as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a map always serialises")
    }

    /// Checks that the map is usable: finite numbers, positive sizes, start and target
    /// inside the arena and clear of the walls.
    pub fn validate(&self, origin: &str) -> Result<(), MapError> {
        let err = |m: String| Err(MapError::new(origin, m));
        let nums = [
            ("arena.min", self.arena.min[0]),
            ("arena.min", self.arena.min[1]),
            ("arena.max", self.arena.max[0]),
            ("arena.max", self.arena.max[1]),
            ("start.position", self.start.position[0]),
            ("start.position", self.start.position[1]),
            ("start.heading", self.start.heading),
            ("target.position", self.target.position[0]),
            ("target.position", self.target.position[1]),
            ("target.radius", self.target.radius),
        ];
        for (i, w) in self.walls.iter().enumerate() {
            for x in w.numbers() {
                if !x.is_finite() {
                    return err(format!(
                        "walls[{i}]: every number must be finite, found {x}"
                    ));
                }
            }
        }
        for (key, x) in nums {
            if !x.is_finite() {
                return err(format!("{key}: must be a finite number, found {x}"));
            }
        }
        self.check_limits(origin)?;
        let (min, max) = (v(self.arena.min), v(self.arena.max));
        if !(max.x > min.x && max.y > min.y) {
            return err(format!(
                "arena: max {:?} must exceed min {:?} in both x and y",
                self.arena.max, self.arena.min
            ));
        }
        if self.target.radius < 0.0 {
            return err(format!(
                "target.radius: must be >= 0, found {}",
                self.target.radius
            ));
        }
        for (i, w) in self.walls.iter().enumerate() {
            if let Wall::Box { size, .. } = w
                && !(size[0] > 0.0 && size[1] > 0.0)
            {
                return err(format!(
                    "walls[{i}]: box size must be positive, found {size:?}"
                ));
            }
            if let Wall::Segment { from, to } = w
                && from == to
            {
                return err(format!("walls[{i}]: segment has zero length"));
            }
        }
        let clearance = |p: Vec2, r: f64, what: &str| -> Result<(), MapError> {
            let inside =
                p.x - r >= min.x && p.x + r <= max.x && p.y - r >= min.y && p.y + r <= max.y;
            if !inside {
                return err(format!(
                    "{what} ({}, {}) is not inside the arena (with radius {r} m)",
                    p.x, p.y
                ));
            }
            for (i, w) in self.walls.iter().enumerate() {
                let d = w
                    .segments()
                    .iter()
                    .map(|s| s.distance(p))
                    .fold(f64::INFINITY, f64::min);
                if w.contains(p) || d < r {
                    return err(format!(
                        "{what} ({}, {}) is inside or within {r} m of walls[{i}]",
                        p.x, p.y
                    ));
                }
            }
            Ok(())
        };
        clearance(v(self.start.position), FOOTBOT_RADIUS, "start")?;
        clearance(v(self.target.position), self.target.radius, "target")?;
        if (v(self.start.position) - v(self.target.position)).norm()
            < FOOTBOT_RADIUS + self.target.radius
        {
            return err("start and target overlap".to_string());
        }
        Ok(())
    }

    /// The size limits: [`MAX_WALLS`], [`MAX_COORDINATE`] and [`MAX_WALL_SIZE`] (numbers
    /// are already known to be finite).
    fn check_limits(&self, origin: &str) -> Result<(), MapError> {
        if self.walls.len() > MAX_WALLS {
            return Err(MapError::new(
                origin,
                format!(
                    "walls: {} walls, more than the limit of {MAX_WALLS}",
                    self.walls.len()
                ),
            ));
        }
        let mut points: Vec<(String, [f64; 2])> = vec![
            ("arena.min".into(), self.arena.min),
            ("arena.max".into(), self.arena.max),
            ("start.position".into(), self.start.position),
            ("target.position".into(), self.target.position),
        ];
        for (i, w) in self.walls.iter().enumerate() {
            match *w {
                Wall::Box { center, size, .. } => {
                    if let Some(s) = size.iter().find(|s| s.abs() > MAX_WALL_SIZE) {
                        return Err(MapError::new(
                            origin,
                            format!(
                                "walls[{i}].size: {} m is beyond the limit of {MAX_WALL_SIZE} m",
                                compact(*s)
                            ),
                        ));
                    }
                    points.push((format!("walls[{i}].center"), center));
                }
                Wall::Segment { from, to } => {
                    points.push((format!("walls[{i}].from"), from));
                    points.push((format!("walls[{i}].to"), to));
                }
            }
        }
        for (key, p) in points {
            if let Some(x) = p.iter().find(|x| x.abs() > MAX_COORDINATE) {
                return Err(MapError::new(
                    origin,
                    format!(
                        "{key}: coordinate {} is beyond the limit of +-{MAX_COORDINATE} m",
                        compact(*x)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The start position.
    pub fn start_position(&self) -> Vec2 {
        v(self.start.position)
    }

    /// The target position.
    pub fn target_position(&self) -> Vec2 {
        v(self.target.position)
    }

    /// This map mirrored in the x axis (y -> -y): a tool for symmetry tests.
    pub fn mirrored_y(&self) -> Map {
        let m = |p: [f64; 2]| [p[0], -p[1]];
        let mut out = self.clone();
        out.arena = Arena {
            min: [self.arena.min[0], -self.arena.max[1]],
            max: [self.arena.max[0], -self.arena.min[1]],
        };
        out.start.position = m(self.start.position);
        out.start.heading = -self.start.heading;
        out.target.position = m(self.target.position);
        out.walls = self
            .walls
            .iter()
            .map(|w| match *w {
                Wall::Box {
                    center,
                    size,
                    angle,
                } => Wall::Box {
                    center: m(center),
                    size,
                    angle: -angle,
                },
                Wall::Segment { from, to } => Wall::Segment {
                    from: m(from),
                    to: m(to),
                },
            })
            .collect();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROOM: &str = "[arena]\nmin = [-5.0, -5.0]\nmax = [5.0, 5.0]\n[start]\nposition = [-4.0, -4.0]\n[target]\nposition = [4.0, 4.0]\n";

    #[test]
    fn coordinates_beyond_the_limit_are_refused_by_key() {
        for (text, key) in [
            (
                ROOM.replace("max = [5.0, 5.0]", "max = [1e300, 5.0]"),
                "arena.max",
            ),
            (
                ROOM.replace("min = [-5.0, -5.0]", "min = [-5.0, -100000.5]"),
                "arena.min",
            ),
            (
                format!(
                    "{ROOM}[[walls]]\ntype = \"segment\"\nfrom = [1e300, 0.0]\nto = [1e300, 1.0]\n"
                ),
                "walls[0].from",
            ),
            (
                format!(
                    "{ROOM}[[walls]]\ntype = \"segment\"\nfrom = [0.0, 0.0]\nto = [4294967288.0, 1.0]\n"
                ),
                "walls[0].to",
            ),
            (
                format!(
                    "{ROOM}[[walls]]\ntype = \"box\"\ncenter = [1e9, 0.0]\nsize = [1.0, 1.0]\n"
                ),
                "walls[0].center",
            ),
            (
                format!(
                    "{ROOM}[[walls]]\ntype = \"box\"\ncenter = [0.0, 0.0]\nsize = [1.0, 3e5]\n"
                ),
                "walls[0].size",
            ),
        ] {
            let e = Map::from_toml(&text, "m.toml").unwrap_err();
            let line = e.to_string();
            assert!(line.starts_with("m.toml: "), "{line}");
            assert!(line.contains(key), "{line} (wanted {key})");
            assert!(line.contains("limit"), "{line}");
            assert!(!line.contains('\n'));
        }
        // The limit itself is allowed.
        let text = ROOM.replace("min = [-5.0, -5.0]", "min = [-100000.0, -5.0]");
        Map::from_toml(&text, "m.toml").unwrap();
    }

    #[test]
    fn too_many_walls_are_refused() {
        let mut map = Map::from_toml(ROOM, "m.toml").unwrap();
        map.walls = vec![
            Wall::Segment {
                from: [0.0, 0.0],
                to: [0.0, 0.1],
            };
            MAX_WALLS + 1
        ];
        let e = map.validate("m.toml").unwrap_err().to_string();
        assert!(
            e.contains("walls") && e.contains(&MAX_WALLS.to_string()),
            "{e}"
        );
        map.walls.pop();
        map.validate("m.toml").unwrap();
    }

    #[test]
    fn only_regular_files_of_bounded_size_are_read() {
        let e = Map::load("/dev/zero").unwrap_err().to_string();
        assert!(
            e.starts_with("/dev/zero: ") && e.contains("regular file"),
            "{e}"
        );
        let dir = std::env::temp_dir().join(format!("bugnav-map-cap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let big = dir.join("big.toml");
        // Sparse: no disk space is used.
        std::fs::File::create(&big)
            .unwrap()
            .set_len(MAX_MAP_FILE_BYTES + 1)
            .unwrap();
        let e = Map::load(&big).unwrap_err().to_string();
        assert!(e.contains(&MAX_MAP_FILE_BYTES.to_string()), "{e}");
        assert!(
            Map::load(&dir)
                .unwrap_err()
                .to_string()
                .contains("regular file")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
