//! Scenario tests of the survey's contact bugs with an unreachable test (Bug1, Bug2 with
//! the original semantics, DistBug) on the full robot, on the maps in `examples/maps/`
//! (docs/survey.md). Path bounds are checked with the full-robot slack, 1.10 x bound +
//! 1 m, with p the length of the followed curve (the box's perimeter + 2 pi d_ref).

use bugnav_core::algorithms::primitives::{M_LINE_EPSILON, MLineCrossing};
use bugnav_core::wall_follower::WallFollowerParams;
use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, Outcome, run_episode};
use bugnav_sim::map::Wall;
use bugnav_sim::registry::{ControllerParams, find};
use bugnav_sim::{Map, World};

const NEW: [&str; 3] = ["bug1", "bug2-original", "distbug"];

fn world(name: &str) -> World {
    World::new(
        Map::load(format!(
            "{}/../../examples/maps/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
}

fn run(world: &World, algo: &str) -> EpisodeResult {
    let mut c = find(algo).unwrap().build(&ControllerParams {
        seed: 42,
        ..ControllerParams::default()
    });
    run_episode(world, c.as_mut(), &EpisodeConfig::default())
}

/// The one box of `world` and the length of the curve the follower traces round it.
fn followed_curve_of_the_box(world: &World) -> f64 {
    let [Wall::Box { size, .. }] = world.map.walls.as_slice() else {
        panic!("expected one box");
    };
    2.0 * (size[0] + size[1]) + 2.0 * std::f64::consts::PI * WallFollowerParams::BUGS.d_ref
}

#[test]
fn in_the_ring_the_new_bugs_report_unreachable_while_com_and_wf_time_out() {
    let w = world("ring");
    let limit = EpisodeConfig::default().time_limit;
    for algo in NEW {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::Unreachable, "{algo}: {}", res.reason);
        assert!(res.time < limit, "{algo}: {} s", res.time);
        // One hit on the ring, one loop round it: the test fired at the first chance.
        assert_eq!(res.hits, 1, "{algo}");
        assert_eq!(
            res.trajectory.last().unwrap().state,
            "unreachable",
            "{algo}"
        );
        println!(
            "{algo}: unreachable after {:.1} s, {:.2} m",
            res.time, res.path_length
        );
    }
    for algo in ["com", "wf"] {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::TimeLimit, "{algo}: {}", res.reason);
    }
}

#[test]
fn in_the_u_trap_com_times_out_and_the_memory_bugs_get_out() {
    let w = world("u_trap");
    let com = run(&w, "com");
    assert_eq!(com.outcome, Outcome::TimeLimit, "{}", com.reason);
    assert!(com.hits >= 5, "Com hit only {} times: not caught", com.hits);
    for algo in ["com1", "bug1", "bug2", "bug2-original"] {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
        println!(
            "{algo}: reached after {:.1} s, {:.2} m",
            res.time, res.path_length
        );
    }
}

#[test]
fn one_wall_the_new_bugs_reach_the_target_within_their_bounds() {
    let w = world("one_wall");
    let d = (w.map.target_position() - w.map.start_position()).norm();
    let p = followed_curve_of_the_box(&w);
    for algo in NEW {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
        assert_eq!(res.hits, 1, "{algo}: a second hit on one convex wall");
        let bound = match algo {
            "bug1" => Some(d + 1.5 * p),
            "bug2-original" => Some(d + p),
            _ => None,
        };
        println!(
            "{algo}: path {:.2} m, D {d:.2} m, p {p:.2} m, bound {bound:?}",
            res.path_length
        );
        if let Some(b) = bound {
            assert!(
                res.path_length <= 1.10 * b + 1.0,
                "{algo}: path {:.2} m over 1.10 x {b:.2} + 1",
                res.path_length
            );
        }
    }
}

#[test]
fn bug1_goes_round_the_whole_wall_before_leaving_at_its_closest_point() {
    let w = world("one_wall");
    let p = followed_curve_of_the_box(&w);
    let res = run(&w, "bug1");
    let hit = res.trajectory.iter().position(|s| s.events.hit).unwrap();
    let leave = res.trajectory.iter().position(|s| s.events.leave).unwrap();
    let followed: f64 = res.trajectory[hit..=leave]
        .windows(2)
        .map(|s| (s[1].pose.position - s[0].pose.position).norm())
        .sum();
    // At least the whole loop (less the match radius before H), at most 1.5 loops.
    assert!(
        followed >= p - 1.0 && followed <= 1.5 * p + 1.0,
        "followed {followed:.2} m of a {p:.2} m curve"
    );
    // The leave point is the boundary point closest to the target (within 5 cm of the
    // closest perceived range of the loop).
    let closest = res.trajectory[hit..leave]
        .iter()
        .map(|s| s.range)
        .fold(f64::INFINITY, f64::min);
    assert!(
        res.trajectory[leave].range <= closest + 0.05,
        "left at {:.3} m, the loop came to {closest:.3} m",
        res.trajectory[leave].range
    );
}

#[test]
fn bug2_original_leaves_only_on_the_m_line_closer_than_the_hit() {
    for map in ["one_wall", "u_trap", "com_trap"] {
        let w = world(map);
        let m = MLineCrossing::new(
            w.map.start_position().to_real(),
            w.map.target_position().to_real(),
            0.0,
        );
        let res = run(&w, "bug2-original");
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{map}: {}", res.reason);
        let mut hit_range = f64::INFINITY;
        let mut leaves = 0;
        for s in &res.trajectory {
            if s.events.hit {
                hit_range = s.range;
            }
            if s.events.leave {
                leaves += 1;
                // Within epsilon of the line, plus one tick of travel (a sign change).
                let off = m.offset(s.estimate.to_real()).abs();
                assert!(
                    off < M_LINE_EPSILON + 0.05,
                    "{map}: left {off:.3} m off the M-line"
                );
                assert!(
                    s.range < hit_range,
                    "{map}: left at {} >= {hit_range}",
                    s.range
                );
            }
        }
        assert!(leaves >= 1, "{map}: no leave");
    }
}
