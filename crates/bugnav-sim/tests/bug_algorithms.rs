//! Scenario tests of the five bug algorithms (issue 3), each asserting behaviour from
//! the recorded events, on the small maps in `examples/maps/`.

use bugnav_core::algorithms::common::{FalseNegativeModel, MLine, RecognitionFailures, matches};
use bugnav_core::algorithms::{alg1, bug2};
use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, Outcome, Sample, run_episode};
use bugnav_sim::registry::{ControllerParams, find};
use bugnav_sim::{Map, World};

const BUGS: [&str; 5] = ["com", "com1", "bug2", "alg1", "alg2"];

fn world(name: &str) -> World {
    World::new(
        Map::load(format!(
            "{}/../../examples/maps/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
}

fn run_with(world: &World, algo: &str, recognition: RecognitionFailures) -> EpisodeResult {
    let mut c = find(algo).unwrap().build(&ControllerParams {
        seed: 42,
        recognition,
        ..ControllerParams::default()
    });
    run_episode(world, c.as_mut(), &EpisodeConfig::default())
}

fn run(world: &World, algo: &str) -> EpisodeResult {
    run_with(world, algo, RecognitionFailures::NONE)
}

/// Each leave sample paired with the hit sample that started its segment.
fn leaves_with_hits(res: &EpisodeResult) -> Vec<(&Sample, &Sample)> {
    let mut last_hit = None;
    let mut out = Vec::new();
    for s in &res.trajectory {
        if s.events.hit {
            last_hit = Some(s);
        }
        if s.events.leave {
            out.push((s, last_hit.expect("a leave before any hit")));
        }
    }
    out
}

#[test]
fn one_wall_between_start_and_target_all_five_reach_the_target() {
    let w = world("one_wall");
    for algo in BUGS {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
        assert!(
            res.hits >= 1 && res.leaves >= 1,
            "{algo} never met the wall"
        );
    }
}

#[test]
fn com_circles_in_the_cup_forever_while_the_others_escape() {
    let w = world("com_trap");
    let com = run(&w, "com");
    assert_eq!(com.outcome, Outcome::TimeLimit, "{}", com.reason);
    // From its first hit on, Com never leaves the cup's inside (x in [-2, 1], |y| < 1.4),
    // and keeps hitting the cup's bottom: it is caught in a loop.
    let first_hit = com.trajectory.iter().position(|s| s.events.hit).unwrap();
    for s in &com.trajectory[first_hit..] {
        let p = s.pose.position;
        assert!(
            p.x > -2.0 && p.x < 1.0 && p.y.abs() < 1.4,
            "Com got out of the cup at {p:?}"
        );
    }
    assert!(com.hits >= 10, "only {} hits in 300 s", com.hits);
    for algo in ["com1", "bug2", "alg1", "alg2"] {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
    }
}

#[test]
fn bug2_and_alg1_leave_only_on_the_m_line_closer_than_the_hit() {
    for map in ["one_wall", "com_trap", "reversal", "room_box"] {
        let w = world(map);
        let m_line = MLine::new((w.map.target_position() - w.map.start_position()).to_real());
        for (algo, tolerance) in [
            ("bug2", bug2::M_LINE_TOLERANCE),
            ("alg1", alg1::M_LINE_TOLERANCE),
        ] {
            let res = run(&w, algo);
            let pairs = leaves_with_hits(&res);
            assert!(!pairs.is_empty(), "{algo} in {map}: no leave");
            for (leave, hit) in pairs {
                let rel = (w.map.target_position() - leave.estimate).to_real();
                let off = m_line.angle_off(rel).abs();
                assert!(
                    off < tolerance,
                    "{algo} in {map}: left {off:.4} rad off the M-line at t = {}",
                    leave.time
                );
                assert!(m_line.contains(rel, tolerance));
                assert!(
                    leave.range < hit.range,
                    "{algo} in {map}: left at {} m, hit at {} m",
                    leave.range,
                    hit.range
                );
            }
        }
    }
}

#[test]
fn com1_and_alg2_leave_only_closer_than_at_the_hit() {
    for map in ["one_wall", "com_trap", "reversal", "room_box"] {
        let w = world(map);
        for algo in ["com1", "alg2"] {
            let res = run(&w, algo);
            let pairs = leaves_with_hits(&res);
            assert!(!pairs.is_empty(), "{algo} in {map}: no leave");
            for (leave, hit) in pairs {
                assert!(
                    leave.range < hit.range,
                    "{algo} in {map}: left at {} m, hit at {} m",
                    leave.range,
                    hit.range
                );
            }
        }
        // Com has no such memory: in the cup it leaves farther away than it hit.
        if map == "com_trap" {
            let com = run(&w, "com");
            assert!(
                leaves_with_hits(&com)
                    .iter()
                    .any(|(l, h)| l.range > h.range)
            );
        }
    }
}

#[test]
fn alg1_and_alg2_reverse_at_a_stored_hit_point_and_win() {
    let w = world("reversal");
    let mut fastest_alg = 0.0f64;
    for algo in ["alg1", "alg2"] {
        let res = run(&w, algo);
        assert_eq!(res.outcome, Outcome::ReachedGoal, "{algo}: {}", res.reason);
        fastest_alg = fastest_alg.max(res.time);
        // Hit points are stored when leaving; the reversal happens where the robot
        // believes it is back at one of them (perfect recognition here).
        let mut stored = Vec::new();
        let mut current_hit = None;
        let mut reversals = 0;
        for s in &res.trajectory {
            if s.events.reversal {
                reversals += 1;
                assert!(
                    stored.iter().any(|h| matches(*h, s.estimate.to_real())),
                    "{algo}: reversal at {:?}, not at a stored hit point {stored:?}",
                    s.estimate
                );
            }
            if s.events.hit {
                current_hit = Some(s.estimate.to_real());
            }
            if s.events.leave {
                stored.push(current_hit.unwrap());
            }
        }
        assert!(reversals >= 1, "{algo} never reversed");
    }
    for algo in ["bug2", "com1"] {
        let res = run(&w, algo);
        assert_eq!(res.reversals, 0);
        assert!(
            res.outcome == Outcome::TimeLimit || res.time > 2.0 * fastest_alg,
            "{algo} took {} s, Alg1/Alg2 at most {fastest_alg} s",
            res.time
        );
    }
}

#[test]
fn alg2_with_false_positives_certain_reverses_at_its_first_opportunity() {
    let w = world("one_wall");
    let always = RecognitionFailures {
        false_positive: 1.0,
        ..RecognitionFailures::NONE
    };
    let res = run_with(&w, "alg2", always);
    let first_hit = res.trajectory.iter().find(|s| s.events.hit).unwrap();
    assert!(first_hit.events.reversal, "no reversal at the first hit");
    // The reversal is a flip of side at the hit: the robot now follows with the wall on
    // its right, so it goes round the wall the other way than with perfect recognition.
    let perfect = run(&w, "alg2");
    let side_of = |r: &EpisodeResult| {
        let leave = r
            .trajectory
            .iter()
            .find(|s| s.events.leave)
            .unwrap()
            .pose
            .position;
        (leave - w.map.start_position())
            .cross(w.map.target_position() - w.map.start_position())
            .signum()
    };
    assert_ne!(side_of(&res), side_of(&perfect), "went round the same way");
}

#[test]
fn alg1_and_alg2_with_false_negatives_certain_never_reverse_on_a_true_match() {
    let w = world("reversal");
    for model in [FalseNegativeModel::PerSegment, FalseNegativeModel::PerTick] {
        let never = RecognitionFailures {
            false_negative: 1.0,
            model,
            ..RecognitionFailures::NONE
        };
        for algo in ["alg1", "alg2"] {
            assert!(
                run(&w, algo).reversals >= 1,
                "{algo} needs a true match in this map"
            );
            let res = run_with(&w, algo, never);
            if model == FalseNegativeModel::PerSegment {
                assert_eq!(res.reversals, 0, "{algo} reversed despite p_FN = 1");
            } else {
                // The per-tick model has no test at the hit: a true match there always
                // reverses; during wall following, p_FN = 1 blocks every match.
                let during_wf = res
                    .trajectory
                    .iter()
                    .filter(|s| s.events.reversal && !s.events.hit)
                    .count();
                assert_eq!(
                    during_wf, 0,
                    "{algo} reversed while following despite p_FN = 1"
                );
            }
        }
    }
}

#[test]
fn bug_runs_are_reproducible_from_their_seed() {
    let w = world("reversal");
    for algo in BUGS {
        assert_eq!(run(&w, algo), run(&w, algo), "{algo}");
    }
}
