//! Property tests of the exact queries: the grid-accelerated ray casts agree with brute
//! force and with an independent marching reference, and the robot never overlaps a wall.

use bugnav_core::Twist;
use bugnav_sim::MapError;
use bugnav_sim::geometry::{Ray, Vec2};
use bugnav_sim::map::{Arena, Map, Start, Target, Wall};
use bugnav_sim::robot::{Pose, RobotParams};
use bugnav_sim::sensors::RangeSensors;
use bugnav_sim::world::{QueryScratch, World};
use proptest::prelude::*;

/// A random map: 1-30 boxes (any angle) and 0-10 segments in a 14 x 14 m arena. Start and
/// target are placed afterwards at free points (or the case is skipped).
fn arb_walls() -> impl Strategy<Value = Vec<Wall>> {
    let boxes = prop::collection::vec(
        (
            (-7.0..7.0f64, -7.0..7.0f64),
            (0.05..4.0f64, 0.05..4.0f64),
            -3.2..3.2f64,
        )
            .prop_map(|((x, y), (w, h), a)| Wall::Box {
                center: [x, y],
                size: [w, h],
                angle: a,
            }),
        1..30,
    );
    let segs = prop::collection::vec(
        ((-7.0..7.0f64, -7.0..7.0f64), (-7.0..7.0f64, -7.0..7.0f64))
            .prop_filter("non-degenerate", |(a, b)| a != b)
            .prop_map(|((x1, y1), (x2, y2))| Wall::Segment {
                from: [x1, y1],
                to: [x2, y2],
            }),
        0..10,
    );
    (boxes, segs).prop_map(|(mut b, s)| {
        b.extend(s);
        b
    })
}

fn map_with(walls: Vec<Wall>, start: [f64; 2], target: [f64; 2]) -> Result<Map, MapError> {
    let map = Map {
        name: "random".into(),
        description: String::new(),
        arena: Arena {
            min: [-7.0, -7.0],
            max: [7.0, 7.0],
        },
        start: Start {
            position: start,
            heading: 0.0,
        },
        target: Target {
            position: target,
            radius: 0.085,
        },
        walls,
    };
    map.validate("random").map(|_| map)
}

/// The map with its start at `s`, or at the first valid point of a 0.5 m lattice
/// around it; `None` if the walls leave no room.
fn map_at_free_start(walls: Vec<Wall>, s: (f64, f64)) -> Option<Map> {
    for ring in 0..14i32 {
        for dx in -ring..=ring {
            for dy in -ring..=ring {
                if dx.abs().max(dy.abs()) != ring {
                    continue;
                }
                let p = [
                    (s.0 + 0.5 * dx as f64).clamp(-6.8, 6.8),
                    (s.1 + 0.5 * dy as f64).clamp(-6.8, 6.8),
                ];
                for target in [[6.8, 6.8], [-6.8, 6.8], [6.8, -6.8], [-6.8, -6.8]] {
                    if let Ok(m) = map_with(walls.clone(), p, target) {
                        return Some(m);
                    }
                }
            }
        }
    }
    None
}

/// Orientation sign of the triangle (a, b, c).
fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b - a).cross(c - a)
}

/// True if the segments p-q and a-b cross (orientation test, independent of the
/// parametric solve the simulator uses).
fn crosses(p: Vec2, q: Vec2, a: Vec2, b: Vec2) -> bool {
    let (d1, d2) = (orient(a, b, p), orient(a, b, q));
    let (d3, d4) = (orient(p, q, a), orient(p, q, b));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && !(d1 == 0.0 && d2 == 0.0)
}

/// Independent reference: march along the ray in 0.5 mm steps and report the first
/// step that ends inside a box or the target disc, or crosses any segment.
fn march(world: &World, ray: &Ray, max: f64) -> f64 {
    let step = 5e-4;
    let mut t = 0.0;
    let mut prev = ray.origin;
    while t <= max {
        let p = ray.origin + ray.dir * t;
        if world.inside_wall(p)
            || world
                .circles()
                .iter()
                .any(|c| (p - c.center).norm() <= c.radius)
            || world.segments().iter().any(|s| crosses(prev, p, s.a, s.b))
        {
            return t;
        }
        prev = p;
        t += step;
    }
    f64::INFINITY
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn grid_ray_cast_equals_brute_force(walls in arb_walls(), o in (-7.5..7.5f64, -7.5..7.5f64), a in -3.2..3.2f64, max in 0.1..12.0f64) {
        let map = Map { walls, ..map_with(vec![], [-6.8, -6.8], [6.8, 6.8]).unwrap() };
        let world = World::new(map);
        let ray = Ray { origin: Vec2::new(o.0, o.1), dir: Vec2::from_angle(a) };
        let mut scratch = QueryScratch::default();
        prop_assert_eq!(world.cast_ray(&ray, max, &mut scratch), world.cast_ray_brute(&ray, max));
    }

    #[test]
    fn grid_scan_equals_brute_force(walls in arb_walls(), s in (-6.5..6.5f64, -6.5..6.5f64), heading in -3.2..3.2f64) {
        let Some(map) = map_at_free_start(walls, s) else { return Ok(()) };
        let world = World::new(map);
        let sensors = RangeSensors::footbot(0.085);
        let pose = Pose { position: world.map.start_position(), heading };
        prop_assert_eq!(sensors.scan(&world, &pose, &mut QueryScratch::default()), sensors.scan_brute(&world, &pose));
    }
}

proptest! {
    // The marching reference is slow: fewer cases.
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn scans_agree_with_marching(walls in arb_walls(), s in (-6.5..6.5f64, -6.5..6.5f64), heading in -3.2..3.2f64) {
        let Some(map) = map_at_free_start(walls, s) else { return Ok(()) };
        let world = World::new(map);
        let sensors = RangeSensors::footbot(0.085);
        let pose = Pose { position: world.map.start_position(), heading };
        let scan = sensors.scan(&world, &pose, &mut QueryScratch::default());
        for i in 0..scan.rays.len() {
            let reference = march(&world, &sensors.ray(&pose, i), 2.0 + 1e-3);
            match scan.rays[i].distance() {
                Some(d) => prop_assert!((d - reference).abs() <= 1e-3, "ray {}: cast {} vs march {}", i, d, reference),
                None => prop_assert!(reference >= 2.0 - 1e-3, "ray {}: out of range but march found {}", i, reference),
            }
        }
    }
}

#[test]
fn robot_never_overlaps_a_wall_in_100_000_random_ticks() {
    use proptest::test_runner::{Config, TestRunner};
    let ticks = std::cell::Cell::new(0usize);
    let blocked = std::cell::Cell::new(0usize);
    let strategy = (
        arb_walls(),
        (-6.5..6.5f64, -6.5..6.5f64),
        prop::collection::vec((-3.0..4.0f64, -8.0..8.0f64), 100),
    );
    let mut runner = TestRunner::new(Config {
        cases: 1100,
        ..Config::default()
    });
    runner
        .run(&strategy, |(walls, s, cmds)| {
            let Some(map) = map_at_free_start(walls, s) else {
                return Ok(());
            };
            let world = World::new(map);
            let robot = RobotParams::default();
            let mut scratch = QueryScratch::default();
            let mut pose = Pose {
                position: world.map.start_position(),
                heading: 0.0,
            };
            for (v, w) in cmds {
                let m = robot.step(&world, pose, Twist::new(v, w), 0.1, &mut scratch);
                let clearance = world.clearance(m.pose.position);
                prop_assert!(
                    clearance >= robot.radius,
                    "overlap: clearance {} < radius at {:?}",
                    clearance,
                    m.pose.position
                );
                prop_assert!(!world.inside_wall(m.pose.position));
                // Rotation is never blocked.
                let expected = bugnav_core::geometry::double::wrap_angle(
                    pose.heading + w * robot.twist_unit * 0.1,
                );
                prop_assert!((m.pose.heading - expected).abs() < 1e-12);
                // Unblocked motion is the exact arc.
                if !m.blocked {
                    let d = bugnav_sim::robot::arc_displacement(
                        pose.heading,
                        v * robot.twist_unit,
                        w * robot.twist_unit,
                        0.1,
                    );
                    prop_assert!((m.pose.position - (pose.position + d)).norm() < 1e-12);
                }
                pose = m.pose;
                ticks.set(ticks.get() + 1);
                blocked.set(blocked.get() + usize::from(m.blocked));
            }
            Ok(())
        })
        .unwrap();
    assert!(
        ticks.get() >= 100_000,
        "only {} ticks were simulated",
        ticks.get()
    );
    // The property is only worth something if walls were really pushed against.
    eprintln!("{} ticks, {} blocked", ticks.get(), blocked.get());
    assert!(
        blocked.get() >= 5_000,
        "only {} ticks met a wall",
        blocked.get()
    );
}

#[test]
fn blocked_motion_slides_along_the_wall() {
    // A wall along x = 1; the robot pushes into it at 45 degrees: it stops at contact and
    // keeps the tangential part of its motion.
    let map = map_with(
        vec![Wall::Segment {
            from: [1.0, -5.0],
            to: [1.0, 5.0],
        }],
        [0.8, 0.0],
        [-5.0, 5.0],
    )
    .unwrap();
    let world = World::new(map);
    let robot = RobotParams::default();
    let mut pose = Pose {
        position: Vec2::new(0.8, 0.0),
        heading: std::f64::consts::FRAC_PI_4,
    };
    let mut scratch = QueryScratch::default();
    for _ in 0..20 {
        pose = robot
            .step(&world, pose, Twist::new(1.0, 0.0), 0.1, &mut scratch)
            .pose;
    }
    assert!(
        (pose.position.x - (1.0 - robot.radius)).abs() < 1e-5,
        "x = {}",
        pose.position.x
    );
    assert!(
        pose.position.y > 0.3,
        "did not slide: y = {}",
        pose.position.y
    );
}
