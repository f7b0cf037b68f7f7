//! Scenario tests of Rev1, Rev2, Pledge, the random walker and IBug on the full robot
//! (docs/survey.md), on the maps in `examples/maps/`.

use bugnav_core::geometry::double::wrap_angle;
use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, Outcome, run_episode};
use bugnav_sim::noise::{NoiseModel, OdometryNoise};
use bugnav_sim::registry::{ControllerParams, find};
use bugnav_sim::{Map, World};

fn world(name: &str) -> World {
    World::new(
        Map::load(format!(
            "{}/../../examples/maps/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
}

fn run_cfg(world: &World, algo: &str, seed: u64, cfg: &EpisodeConfig) -> EpisodeResult {
    let mut c = find(algo).unwrap().build(&ControllerParams {
        seed,
        ..ControllerParams::default()
    });
    run_episode(world, c.as_mut(), cfg)
}

fn run(world: &World, algo: &str) -> EpisodeResult {
    run_cfg(world, algo, 42, &EpisodeConfig::default())
}

#[test]
fn rev1_rev2_and_ibug_reach_the_target_past_one_wall() {
    let w = world("one_wall");
    for algo in ["rev1", "rev2", "ibug"] {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
        assert!(
            res.hits >= 1 && res.leaves >= 1,
            "{algo} never met the wall"
        );
    }
}

#[test]
fn the_random_walker_reaches_the_target_past_one_wall_by_luck_and_deterministically() {
    let w = world("one_wall");
    let cfg = EpisodeConfig {
        time_limit: 1200.0,
        ..EpisodeConfig::default()
    };
    let reached = (1..=10)
        .filter(|&seed| run_cfg(&w, "random-walk", seed, &cfg).outcome == Outcome::ReachedGoal)
        .count();
    println!("random-walk: {reached} of 10 seeds reach the target within 1200 s");
    assert!(
        reached >= 5,
        "only {reached} of 10 seeds reached the target"
    );
    let poses = |seed| -> Vec<(f64, f64)> {
        run_cfg(&w, "random-walk", seed, &cfg)
            .trajectory
            .iter()
            .map(|s| (s.pose.position.x, s.pose.position.y))
            .collect()
    };
    assert_eq!(poses(3), poses(3), "same seed, different walks");
    assert_ne!(poses(3), poses(4), "different seeds, the same walk");
}

#[test]
fn pledge_past_one_wall_leaves_facing_its_preferred_heading_then_re_aims_at_the_beacon() {
    // Pledge leaves the wall where its turn counter is back at 0, facing the start's
    // bearing to the target; that line passes the target 1.5 m off, outside the goal
    // disc, so at the leave it re-aims at the beacon (the adaptation) and arrives.
    let w = world("one_wall");
    let res = run(&w, "pledge");
    println!(
        "pledge: {:?} in {:.1} s, path {:.2} m",
        res.outcome, res.time, res.path_length
    );
    assert_eq!(res.outcome, Outcome::ReachedGoal, "{}", res.reason);
    let preferred = core::f64::consts::FRAC_PI_4; // (-4, -4) to (4, 4)
    let t = &res.trajectory;
    let leaves: Vec<usize> = (0..t.len()).filter(|&k| t[k].events.leave).collect();
    assert_eq!(leaves.len(), 1, "{} leaves", leaves.len());
    let l = &t[leaves[0]];
    let off = wrap_angle(l.pose.heading - preferred).abs();
    assert!(
        off < 6f64.to_radians(),
        "left {off} rad off the preferred heading"
    );
    // Then it drives along the bearing to the target from the leave point, not along 45
    // degrees: the first tick of driving after the leave heads at the target.
    let go = t[leaves[0]..]
        .iter()
        .find(|s| s.state == "go")
        .expect("never drove again");
    let to_target = libm::atan2(4.0 - go.pose.position.y, 4.0 - go.pose.position.x);
    assert!(wrap_angle(go.pose.heading - to_target).abs() < 0.1);
    assert!(wrap_angle(go.pose.heading - preferred).abs() > 0.1);
}

#[test]
fn pledge_escapes_the_spiral_room_where_the_plain_wall_follower_circles() {
    let w = world("spiral");
    let inside = |x: f64, y: f64| x.abs() < 3.0 && y.abs() < 3.0;
    let res = run(&w, "pledge");
    let t = &res.trajectory;
    let preferred = libm::atan2(-2.5, 7.0); // (0, -1) to (7, -3.5)
    let first_hit = t.iter().position(|s| s.events.hit).unwrap();
    let leave = t.iter().position(|s| s.events.leave).expect("never left");
    // The turning from the hit to the leave, unwrapped as Pledge counts it: inside the
    // room it goes past -3 pi / 2 (three inner corners; measured -5.9 rad), and it is back
    // at 0 at the leave, outside.
    let mut turned = 0.0;
    let mut full_loop_inside = false;
    for k in first_hit + 1..=leave {
        turned += wrap_angle(t[k].pose.heading - t[k - 1].pose.heading);
        let p = t[k].pose.position;
        full_loop_inside |= turned <= -1.5 * core::f64::consts::PI && inside(p.x, p.y);
    }
    println!("pledge: turned {turned:.3} rad from hit to leave");
    assert!(
        full_loop_inside,
        "never turned past -3 pi / 2 inside the room"
    );
    assert!(
        turned.abs() < 6f64.to_radians(),
        "counter {turned} at the leave"
    );
    // It left outside the room, facing the preferred heading (counter back at 0).
    let l = &t[leave];
    assert!(
        !inside(l.pose.position.x, l.pose.position.y),
        "left inside, at {:?}",
        l.pose.position
    );
    assert!(wrap_angle(l.pose.heading - preferred).abs() < 6f64.to_radians());
    // The plain wall follower, started the same way, never gets out of the room's reach.
    let wf = run(&w, "wf");
    assert_eq!(wf.outcome, Outcome::TimeLimit, "{}", wf.reason);
}

#[test]
fn distbug_rev1_and_rev2_cross_the_comb() {
    // The comb is this project's scene of the paper's Fig. 6 kind, the one it draws
    // for DistBug, Rev1 and Rev2: a long wall with pockets across the M-line.
    let w = world("reversal");
    for algo in ["distbug", "rev1", "rev2"] {
        let res = run(&w, algo);
        println!(
            "{algo}: {:?} in {:.1} s, path {:.2} m, {} hits, {} reversals",
            res.outcome, res.time, res.path_length, res.hits, res.reversals
        );
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
    }
}

/// The side chosen at each hit, read from the command of the hit's tick: the follower
/// first turns in place away from the wall, clockwise (w < 0) with the wall on the left.
fn sides_at_hits(res: &EpisodeResult) -> Vec<&'static str> {
    res.trajectory
        .iter()
        .filter(|s| s.events.hit)
        .map(|s| if s.cmd.w < 0.0 { "left" } else { "right" })
        .collect()
}

#[test]
fn rev1_and_rev2_alternate_their_side_then_reverse_at_the_first_hit_point_and_arrive() {
    // Rev1 in the two posts joined at the top, Rev2 in the mirrored G: the second hit
    // point is new, so it gets the other side, and that way leads back to the first hit
    // point, where the robot reverses and then gets out.
    for (map, algo) in [("alternation", "rev1"), ("mirrored_g", "rev2")] {
        let res = run(&world(map), algo);
        let t = &res.trajectory;
        println!(
            "{algo} in {map}: {:?} in {:.1} s, path {:.2} m, sides {:?}, {} reversals",
            res.outcome,
            res.time,
            res.path_length,
            sides_at_hits(&res),
            res.reversals
        );
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
        assert_eq!(sides_at_hits(&res), ["left", "right"], "{algo} in {map}");
        assert_eq!(res.reversals, 1, "{algo} in {map}");
        let first_hit = t.iter().find(|s| s.events.hit).unwrap().pose.position;
        let reversal = t.iter().position(|s| s.events.reversal).unwrap();
        let second_hit = t.iter().rposition(|s| s.events.hit).unwrap();
        assert!(
            reversal > second_hit,
            "{algo} reversed before its second hit"
        );
        let at = t[reversal].pose.position;
        assert!(
            (at - first_hit).norm() < 0.6,
            "{algo} reversed at {at:?}, not at its first hit point {first_hit:?}"
        );
    }
}

#[test]
fn ibug_ignores_odometry_noise_entirely() {
    for map in ["one_wall", "com_trap", "reversal", "mirrored_g"] {
        let w = world(map);
        let trace = |sigma: f64| -> Vec<(f64, f64, f64, f64, f64)> {
            let cfg = EpisodeConfig {
                noise: NoiseModel {
                    odometry: OdometryNoise::AsCoded {
                        sigma_per_tick: sigma,
                    },
                    ..NoiseModel::default()
                },
                noise_seed: 9,
                ..EpisodeConfig::default()
            };
            run_cfg(&w, "ibug", 42, &cfg)
                .trajectory
                .iter()
                .map(|s| {
                    (
                        s.pose.position.x,
                        s.pose.position.y,
                        s.pose.heading,
                        s.cmd.v,
                        s.cmd.w,
                    )
                })
                .collect()
        };
        let clean = trace(0.0);
        assert!(clean.len() > 100, "{map}: a trivial run");
        assert_eq!(
            clean,
            trace(0.5),
            "{map}: odometry noise changed IBug's run"
        );
    }
}
