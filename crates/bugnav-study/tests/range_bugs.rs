//! The range bugs (docs/survey.md, "Range bugs"): TangentBug's path bound on the
//! idealised harness, the endpoint detection against brute force on random maps, and
//! the survey's scenes on the full robot (the ring around the target, a corridor).

use bugnav_core::algorithms::range::{DISCONTINUITY, EndpointKind, LiveRing, for_each_endpoint};
use bugnav_core::geometry::double::Vec2;
use bugnav_core::sensors::double::{BODY_RADIUS, ring_angle};
use bugnav_core::sensors::{Range, Side};
use bugnav_core::{Observation, Range as R};
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_sim::episode::{EpisodeConfig, Outcome as EpisodeOutcome, run_episode};
use bugnav_sim::idealised::{Obstacle, Outcome, Scene, tangentbug};
use bugnav_sim::registry::{ControllerParams, find};
use bugnav_sim::robot::Pose;
use bugnav_sim::sensors::{RingSensors, SensorConfig};
use bugnav_sim::world::QueryScratch;
use bugnav_sim::{Map, World};
use proptest::prelude::*;

const DS: f64 = 0.02;

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// TangentBug's bound P <= D + sum p_i (1 + m_i) with m_i = 1 for a convex obstacle:
    /// D + 2p, for one rectangle on the M-line (p: the followed curve's length).
    #[test]
    fn tangentbug_path_is_within_d_plus_2p_for_one_convex_obstacle(
        w in 0.6..3.0f64, h in 0.6..3.0f64, angle in -3.2..3.2f64,
        along in 0.35..0.65f64, across in -0.4..0.4f64,
    ) {
        // The idealised harness works in the core's vectors.
        let v = bugnav_core::Vec2::new;
        let (start, target) = (v(-5.0, 0.0), v(5.0, 0.0));
        let center = v(-5.0 + 10.0 * along, across);
        let o = Obstacle::rectangle(center, [w, h], angle, 0.4);
        prop_assume!(o.signed_distance(start) > 0.5 && o.signed_distance(target) > 0.5);
        prop_assume!(o.blocks(start, target) || o.entry(start, target).is_some());
        let p = o.curve_length();
        let scene = Scene { start, target, obstacles: vec![o] };
        let run = tangentbug(&scene, DS);
        prop_assert_eq!(run.outcome, Outcome::Reached, "{:?}", run.hits);
        let bound = 10.0 + 2.0 * p;
        prop_assert!(run.path_length <= bound + 1e-6 * bound + 4.0 * DS,
            "path {} > D + 2p = {}", run.path_length, bound);
    }
}

#[test]
fn tangentbug_goes_straight_in_an_empty_scene() {
    let scene = Scene {
        start: bugnav_core::Vec2::new(-5.0, 0.0),
        target: bugnav_core::Vec2::new(5.0, 0.0),
        obstacles: vec![],
    };
    let run = tangentbug(&scene, DS);
    assert_eq!(run.outcome, Outcome::Reached);
    assert!((run.path_length - 10.0).abs() < 1e-9);
}

/// The endpoints by definition, one pair of neighbours at a time, from brute-force casts.
fn brute_endpoints(ring: &[Range], x: Vec2) -> Vec<(usize, Vec2, Side)> {
    let n = ring.len();
    let point = |j: usize, r: f64| x + Vec2::from_angle(ring_angle(j, n)) * (BODY_RADIUS + r);
    let mut out = Vec::new();
    for j in 0..n {
        let k = (j + 1) % n;
        match (ring[j], ring[k]) {
            (R::Hit(a), R::Hit(b)) if (a - b).abs() > DISCONTINUITY => {
                let (i, r, side) = if a < b {
                    (j, a, Side::Left)
                } else {
                    (k, b, Side::Right)
                };
                out.push((i, point(i, r), side));
            }
            (R::Hit(a), R::OutOfRange) => out.push((j, point(j, a), Side::Left)),
            (R::OutOfRange, R::Hit(b)) => out.push((k, point(k, b), Side::Right)),
            _ => {}
        }
    }
    out
}

#[test]
fn endpoints_match_brute_force_on_random_generated_maps() {
    let mut checked = 0;
    for seed in 0..12u64 {
        let map = generate(&GeneratorParams::default(), seed).expect("generated map");
        let world = World::new(map);
        let mut ring = RingSensors::new(120, BODY_RADIUS);
        let mut rng = bugnav_core::rng::Pcg32::new(seed);
        let (lo, hi) = (world.map.arena.min, world.map.arena.max);
        let mut poses = 0;
        while poses < 20 {
            let p = Vec2::new(
                lo[0] + (hi[0] - lo[0]) * rng.next_f64(),
                lo[1] + (hi[1] - lo[1]) * rng.next_f64(),
            );
            if world.clearance(p) < 0.2 {
                continue;
            }
            poses += 1;
            let pose = Pose {
                position: p,
                heading: rng.next_f64() * 6.0 - 3.0,
            };
            let (mut fast, mut brute) = (Vec::new(), Vec::new());
            ring.scan(&world, &pose, &mut QueryScratch::default(), &mut fast);
            ring.scan_brute(&world, &pose, &mut brute);
            assert_eq!(
                fast, brute,
                "seed {seed} pose {pose:?}: culled scan differs"
            );
            let obs = Observation {
                ring: &fast,
                position: p.to_real(),
                heading: pose.heading,
                ..Observation::empty()
            };
            let mut got = Vec::new();
            for_each_endpoint(&LiveRing::of(&obs), |e| {
                assert_eq!(e.kind, EndpointKind::Discontinuity);
                got.push((e.ray, e.point, e.free_side));
            });
            // The brute force in the robot's frame, rotated to the world.
            let want: Vec<_> = brute_endpoints(&brute, Vec2::ZERO)
                .into_iter()
                .map(|(j, q, s)| (j, p + q.rotated(pose.heading), s))
                .collect();
            assert_eq!(got.len(), want.len(), "seed {seed}: endpoint count");
            for ((gj, gp, gs), (wj, wp, ws)) in got.iter().zip(&want) {
                assert_eq!((gj, gs), (wj, ws));
                let gp = &Vec2::from(*gp);
                assert!((*gp - *wp).norm() < 1e-9, "{gp:?} vs {wp:?}");
                // Every endpoint lies on a wall.
                assert!(
                    world.clearance(*gp) < 1e-6,
                    "endpoint {gp:?} is off the walls"
                );
            }
            checked += got.len();
        }
    }
    assert!(checked > 200, "only {checked} endpoints checked");
}

/// The culled scan's corner cases: poses on a grid, headings on the axes, so that rays
/// pass exactly through box corners (where rounding can let one slip past both faces
/// and meet a back face: culling must then cast that back face too).
#[test]
fn the_ring_scan_equals_brute_force_where_rays_meet_corners_exactly() {
    let mut ring = RingSensors::new(120, BODY_RADIUS);
    let (mut fast, mut brute) = (Vec::new(), Vec::new());
    let mut scratch = QueryScratch::default();
    let mut scans = 0;
    for seed in [1u64, 18] {
        let world = World::new(generate(&GeneratorParams::default(), seed).expect("generated map"));
        for ix in -13..=13 {
            for iy in -13..=13 {
                let p = Vec2::new(f64::from(ix) * 0.5, f64::from(iy) * 0.5);
                if world.clearance(p) <= 0.1 || world.inside_wall(p) {
                    continue;
                }
                for heading in [0.0, std::f64::consts::PI, std::f64::consts::TAU / 120.0] {
                    let pose = Pose {
                        position: p,
                        heading,
                    };
                    ring.scan(&world, &pose, &mut scratch, &mut fast);
                    ring.scan_brute(&world, &pose, &mut brute);
                    assert_eq!(fast, brute, "seed {seed}, {pose:?}");
                    scans += 1;
                }
            }
        }
    }
    assert!(scans > 1000, "only {scans} scans");
}

fn run(map: &Map, algo: &str, sensor: SensorConfig) -> bugnav_sim::episode::EpisodeResult {
    let world = World::new(map.clone());
    let mut c = find(algo).unwrap().build(&ControllerParams::default());
    run_episode(
        &world,
        c.as_mut(),
        &EpisodeConfig {
            sensor,
            record_trajectory: false,
            ..EpisodeConfig::default()
        },
    )
}

fn example(name: &str) -> Map {
    Map::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/").to_string() + name)
        .unwrap()
}

#[test]
fn tangentbug_finds_the_target_inside_the_ring_unreachable() {
    let res = run(&example("ring.toml"), "tangentbug", SensorConfig::OMNI);
    assert_eq!(res.outcome, EpisodeOutcome::Unreachable, "{}", res.reason);
}

/// A corridor with a wall across it, open at one end: TangentBug sees the way round
/// and takes it; Bug2 follows the wall to the M-line.
const CORRIDOR: &str = r#"
name = "corridor"
[arena]
min = [-7.0, -3.0]
max = [7.0, 3.0]
[start]
position = [-5.0, 0.0]
heading = 0.0
[target]
position = [5.0, 0.0]
[[walls]]
type = "box"
center = [0.0, -0.5]
size = [0.2, 5.0]
"#;

#[test]
fn in_the_corridor_tangentbug_s_path_is_shorter_than_bug2_s() {
    let map = Map::from_toml(CORRIDOR, "corridor").unwrap();
    let t = run(&map, "tangentbug", SensorConfig::OMNI);
    let b = run(&map, "bug2", SensorConfig::Wedge);
    assert_eq!(t.outcome, EpisodeOutcome::ReachedGoal, "{}", t.reason);
    assert_eq!(b.outcome, EpisodeOutcome::ReachedGoal, "{}", b.reason);
    assert!(
        t.path_length < b.path_length,
        "tangentbug {} m, bug2 {} m",
        t.path_length,
        b.path_length
    );
}

#[test]
fn every_range_bug_reaches_the_goal_past_one_wall_with_its_own_sensor() {
    for name in [
        "tangentbug",
        "tangentbug-look",
        "visbug21",
        "insertbug",
        "randombug",
        "wedgebug",
        "cautiousbug",
        "fuzzybug",
    ] {
        let a = find(name).unwrap();
        let res = run(&example("one_wall.toml"), name, a.robot.default_sensor());
        assert_eq!(
            res.outcome,
            EpisodeOutcome::ReachedGoal,
            "{name}: {}",
            res.reason
        );
    }
}
