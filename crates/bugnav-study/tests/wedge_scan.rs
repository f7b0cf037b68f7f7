//! The paper's 24-ray scan, culled (walls cached near the robot, skipped by box, reach and
//! angle), reads exactly what casting every ray against every wall reads: along real
//! trajectories (the cache serving tick after tick), from poses far apart with one
//! scratch (the cache refreshed), across worlds with one scratch, and where rays meet
//! box corners exactly. Every cast kernel this CPU runs (`bugnav_sim::batch`: portable
//! and AVX) is checked, and the kernels' readings are compared bit for bit.

use bugnav_core::rng::Pcg32;
use bugnav_core::sensors::double::BODY_RADIUS;
use bugnav_core::{Range, Scan};
use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_sim::batch::Kernel;
use bugnav_sim::episode::{EpisodeConfig, run_episode};
use bugnav_sim::geometry::Vec2;
use bugnav_sim::registry::{ControllerParams, find};
use bugnav_sim::robot::Pose;
use bugnav_sim::sensors::{RangeSensors, RingSensors};
use bugnav_sim::world::QueryScratch;
use bugnav_sim::{Map, World};

fn world(seed: u64) -> World {
    World::new(generate(&GeneratorParams::default(), seed).expect("a generated map"))
}

/// The paper's sensors, once per kernel this CPU runs, the portable one first.
fn sensors() -> Vec<RangeSensors> {
    Kernel::available()
        .map(|k| RangeSensors::footbot(BODY_RADIUS).with_kernel(k))
        .collect()
}

/// A scan's readings as bits (out of range as all ones): signed zeros told apart.
fn bits(scan: &Scan) -> Vec<u64> {
    scan.rays
        .iter()
        .map(|r| match r {
            Range::Hit(t) => t.to_bits(),
            Range::OutOfRange => u64::MAX,
        })
        .collect()
}

/// Asserts that every kernel's scan from `pose` is the brute-force scan, and that the
/// kernels agree bit for bit.
fn check(
    sensors: &[RangeSensors],
    world: &World,
    pose: &Pose,
    scratch: &mut QueryScratch,
    what: &str,
) {
    let brute = sensors[0].scan_brute(world, pose);
    let portable = sensors[0].scan(world, pose, scratch);
    assert_eq!(portable, brute, "{what}");
    for s in &sensors[1..] {
        assert_eq!(
            bits(&s.scan(world, pose, scratch)),
            bits(&portable),
            "{what}, AVX"
        );
    }
}

#[test]
fn along_real_trajectories_the_culled_scan_is_the_brute_force_scan() {
    let sensors = sensors();
    let mut scans = 0;
    for seed in 0..6 {
        let world = world(seed);
        for algo in ["wf", "com1", "alg2", "distbug"] {
            let cfg = EpisodeConfig {
                time_limit: 120.0,
                ..EpisodeConfig::default()
            };
            let mut c = find(algo).unwrap().build(&ControllerParams::default());
            let res = run_episode(&world, c.as_mut(), &cfg);
            let mut scratch = QueryScratch::default();
            for s in &res.trajectory {
                let what = format!("{algo} in generated {seed}, tick {}", s.tick);
                check(&sensors, &world, &s.pose, &mut scratch, &what);
                scans += 1;
            }
        }
    }
    assert!(scans > 10_000, "only {scans} scans");
}

#[test]
fn from_scattered_poses_and_across_worlds_one_scratch_serves() {
    let sensors = sensors();
    let mut rings = rings();
    let worlds: Vec<World> = (10..14).map(world).collect();
    let mut rng = Pcg32::new(5);
    let mut scratch = QueryScratch::default();
    let mut scans = 0;
    while scans < 20_000 {
        let world = &worlds[rng.below(worlds.len() as u32) as usize];
        let p = Vec2::new(-7.0 + 14.0 * rng.next_f64(), -7.0 + 14.0 * rng.next_f64());
        if world.clearance(p) <= BODY_RADIUS || world.inside_wall(p) {
            continue;
        }
        // Short hops (within the cache's slack) and long jumps, any heading, some far
        // outside (-pi, pi].
        for _ in 0..5 {
            let hop = Vec2::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * 0.4;
            let pose = Pose {
                position: p + hop,
                heading: rng.next_f64() * 40.0 - 20.0,
            };
            check(&sensors, world, &pose, &mut scratch, &format!("{pose:?}"));
            // The ring's back-face culling holds where a robot can be: clear of walls
            // (a hop may land inside one).
            let free =
                world.clearance(pose.position) > BODY_RADIUS && !world.inside_wall(pose.position);
            if scans % 10 == 0 && free {
                check_ring(&mut rings, world, &pose, &mut scratch, &format!("{pose:?}"));
            }
            scans += 1;
        }
    }
}

/// The omnidirectional ring's sensors, once per kernel this CPU runs, the portable one
/// (the ring's default) first.
fn rings() -> Vec<RingSensors> {
    Kernel::available()
        .map(|k| RingSensors::new(120, BODY_RADIUS).with_kernel(k))
        .collect()
}

/// Asserts that every kernel's ring scan from `pose` is the brute-force scan, and that
/// the kernels agree bit for bit.
fn check_ring(
    rings: &mut [RingSensors],
    world: &World,
    pose: &Pose,
    scratch: &mut QueryScratch,
    what: &str,
) {
    let bits = |v: &[Range]| {
        v.iter()
            .map(|r| r.distance().map_or(u64::MAX, f64::to_bits))
            .collect::<Vec<_>>()
    };
    let (mut brute, mut first, mut fast) = (Vec::new(), Vec::new(), Vec::new());
    rings[0].scan_brute(world, pose, &mut brute);
    for (k, ring) in rings.iter_mut().enumerate() {
        ring.scan(world, pose, scratch, &mut fast);
        assert_eq!(fast, brute, "ring, {what}, kernel {k}");
        if k == 0 {
            first.clone_from(&fast);
        }
        assert_eq!(bits(&fast), bits(&first), "ring, {what}, kernel {k}");
    }
}

#[test]
fn where_rays_meet_corners_exactly_the_culled_scan_is_the_brute_force_scan() {
    let sensors = sensors();
    let mut scratch = QueryScratch::default();
    let mut scans = 0;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/maps/mirrored_g.toml"
    );
    let worlds = [world(1), world(18), World::new(Map::load(path).unwrap())];
    for world in &worlds {
        for ix in -28..=28 {
            for iy in -28..=28 {
                let p = Vec2::new(f64::from(ix) * 0.25, f64::from(iy) * 0.25);
                if world.clearance(p) <= BODY_RADIUS || world.inside_wall(p) {
                    continue;
                }
                for k in 0..8 {
                    let pose = Pose {
                        position: p,
                        heading: f64::from(k) * std::f64::consts::FRAC_PI_4,
                    };
                    check(&sensors, world, &pose, &mut scratch, &format!("{pose:?}"));
                    scans += 1;
                }
            }
        }
    }
    assert!(scans > 10_000, "only {scans} scans");
}

#[test]
fn headings_of_many_turns_are_scanned_as_their_direction() {
    let sensors = sensors();
    let mut rings = rings();
    let world = world(4);
    let mut rng = Pcg32::new(9);
    let mut scratch = QueryScratch::default();
    let mut scans = 0;
    while scans < 2_000 {
        let p = Vec2::new(-7.0 + 14.0 * rng.next_f64(), -7.0 + 14.0 * rng.next_f64());
        if world.clearance(p) <= BODY_RADIUS || world.inside_wall(p) {
            continue;
        }
        let turns = [1e3, -4e7, 3e12, -1e15, 6e18, 1e300][scans % 6];
        let pose = Pose {
            position: p,
            heading: turns * (1.0 + rng.next_f64()),
        };
        check(&sensors, &world, &pose, &mut scratch, &format!("{pose:?}"));
        check_ring(
            &mut rings,
            &world,
            &pose,
            &mut scratch,
            &format!("{pose:?}"),
        );
        scans += 1;
    }
    // Not a number: no panic, and nothing seen, as by brute force.
    let pose = Pose {
        position: Vec2::new(0.0, 0.0),
        heading: f64::INFINITY,
    };
    check(
        &sensors,
        &world,
        &pose,
        &mut scratch,
        "a heading of infinity",
    );
}
