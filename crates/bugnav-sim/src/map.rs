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

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::geometry::{Segment, Vec2};

/// The radius of the ARGoS FootBot, used for the robot and the target tower, m.
pub const FOOTBOT_RADIUS: f64 = 0.085036758;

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
        let text = std::fs::read_to_string(path)
            .map_err(|e| MapError::new(&origin, format!("cannot read: {e}")))?;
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
