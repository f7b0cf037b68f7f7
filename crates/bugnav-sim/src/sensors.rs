//! The range sensors: 24 single-beam rays of 2 m from the body surface (docs/as-run.md
//! section 1.2), cast exactly against the world.

use bugnav_core::sensors::{MAX_RANGE, NUM_RAYS, RAY_ANGLES};
use bugnav_core::{Range, Scan};

use crate::geometry::{Ray, Vec2};
use crate::robot::Pose;
use crate::world::{QueryScratch, World};

/// The range-sensor ring.
#[derive(Clone, Debug)]
pub struct RangeSensors {
    /// Body radius: rays start on the body's surface, pointing radially, m.
    pub radius: f64,
    /// Maximum range, m.
    pub max_range: f64,
    /// Unit ray directions in the body frame.
    dirs: [Vec2; NUM_RAYS],
}

impl RangeSensors {
    /// The FootBot ring of the paper: the layout of [`bugnav_core::sensors`], 2 m range.
    pub fn footbot(radius: f64) -> Self {
        RangeSensors {
            radius,
            max_range: MAX_RANGE,
            dirs: RAY_ANGLES.map(Vec2::from_angle),
        }
    }

    /// The ray `i` for the robot at `pose`.
    pub fn ray(&self, pose: &Pose, i: usize) -> Ray {
        let dir = self.dirs[i].rotated(pose.heading);
        Ray {
            origin: pose.position + dir * self.radius,
            dir,
        }
    }

    fn reading(&self, t: f64) -> Range {
        if t <= self.max_range {
            Range::Hit(t)
        } else {
            Range::OutOfRange
        }
    }

    /// One scan from `pose`: every wall within range of the ring is gathered once from
    /// the grid, then the 24 rays are cast against those.
    ///
    /// ```
    /// use bugnav_sim::{Map, World, sensors::RangeSensors, robot::Pose, world::QueryScratch};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
    /// let world = World::new(Map::load(path).unwrap());
    /// let s = RangeSensors::footbot(0.085);
    /// let pose = Pose { position: world.map.start_position(), heading: 0.0 };
    /// assert_eq!(s.scan(&world, &pose, &mut QueryScratch::default()), s.scan_brute(&world, &pose));
    /// ```
    pub fn scan(&self, world: &World, pose: &Pose, scratch: &mut QueryScratch) -> Scan {
        world.query_near(pose.position, self.radius + self.max_range, scratch);
        let mut scan = Scan::open();
        for (i, r) in scan.rays.iter_mut().enumerate() {
            *r = self.reading(world.cast_among(&self.ray(pose, i), &scratch.candidates));
        }
        scan
    }

    /// The reference for [`RangeSensors::scan`]: every ray against every wall.
    pub fn scan_brute(&self, world: &World, pose: &Pose) -> Scan {
        let mut scan = Scan::open();
        for (i, r) in scan.rays.iter_mut().enumerate() {
            *r = self.reading(world.cast_ray_brute(&self.ray(pose, i), f64::INFINITY));
        }
        scan
    }
}
