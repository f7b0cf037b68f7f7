//! The classical path bounds of Bug1 and Bug2, asserted on the idealised harness
//! (`bugnav_sim::idealised`): a point robot on the exact followed curves of random
//! convex obstacles, with the procedures driven by the core's primitives.

use bugnav_core::Vec2;
use bugnav_core::algorithms::primitives::{ARM_RADIUS, MATCH_RADIUS};
use bugnav_sim::idealised::{Obstacle, Outcome, Run, Scene, bug1, bug2};
use proptest::prelude::*;

/// The step, m.
const DS: f64 = 0.01;

/// 1e-6 relative plus a few steps per obstacle met.
fn tolerance(bound: f64, run: &Run) -> f64 {
    1e-6 * bound + 4.0 * DS * (1 + run.hits.len()) as f64
}

/// One candidate obstacle: a rotated rectangle or a convex polygon inscribed in a circle
/// (jittered regular angles), centred near the M-line.
#[derive(Clone, Debug)]
enum Shape {
    Rect {
        size: [f64; 2],
        angle: f64,
    },
    Poly {
        radius: f64,
        jitter: Vec<f64>,
        phase: f64,
    },
}

fn arb_shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        ((0.8..3.0f64, 0.8..3.0f64), -3.2..3.2f64).prop_map(|((w, h), angle)| Shape::Rect {
            size: [w, h],
            angle
        }),
        (
            0.7..2.0f64,
            prop::collection::vec(-0.3..0.3f64, 3..9),
            -3.2..3.2f64
        )
            .prop_map(|(radius, jitter, phase)| Shape::Poly {
                radius,
                jitter,
                phase
            }),
    ]
}

/// Builds the obstacle at `center`; returns it with its bounding radius.
fn build(shape: &Shape, center: Vec2, d_ref: f64) -> (Obstacle, f64) {
    match shape {
        Shape::Rect { size, angle } => (
            Obstacle::rectangle(center, *size, *angle, d_ref),
            0.5 * libm::hypot(size[0], size[1]),
        ),
        Shape::Poly {
            radius,
            jitter,
            phase,
        } => {
            let n = jitter.len() as f64;
            let v = jitter
                .iter()
                .enumerate()
                .map(|(k, j)| {
                    let a = phase + (k as f64 + j) * std::f64::consts::TAU / n;
                    center + Vec2::from_angle(a) * *radius
                })
                .collect();
            (Obstacle::new(v, d_ref), *radius)
        }
    }
}

/// The followed region's width (the polygon's, the smallest over its edges of the
/// farthest vertex from the edge's line, plus 2 d_ref).
fn width(o: &Obstacle) -> f64 {
    let v = o.vertices();
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, e) = (v[i], v[(i + 1) % n] - v[i]);
            v.iter()
                .map(|p| e.cross(*p - a).abs() / e.norm())
                .fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
        + 2.0 * o.d_ref()
}

/// Whether Bug2's "back at H" (a [`MATCH_RADIUS`] match, see the harness's doc) can
/// only fire after a loop: the M-line's chord through the obstacle is 0 or longer than
/// 2 MATCH_RADIUS, and the followed region is wider than MATCH_RADIUS. Otherwise the
/// robot passes within the match radius of H on its way to the leave point and Bug2
/// stops as unreachable (`bug2_short_chord_is_a_false_unreachable` shows it): a
/// limit of the primitive's radius, not of the bound, so Bug2's scenes leave such
/// obstacles out; Bug1's do not (its loop closes on the curve parameter of H).
fn match_is_unambiguous(o: &Obstacle, s: Vec2, t: Vec2) -> bool {
    let chord = o.chord(s, t);
    (chord == 0.0 || chord > 2.0 * MATCH_RADIUS) && width(o) > MATCH_RADIUS
}

/// A random scene: S and T anywhere in a 16 m square, up to five candidates centred
/// near the M-line; a candidate is kept if its bounding disc (grown by d_ref and a
/// margin) clears S, T and the kept ones, if [`latch_can_arm`], and, for Bug2's scenes (`for_bug2`), if
/// [`match_is_unambiguous`].
fn arb_scene(for_bug2: bool) -> impl Strategy<Value = Scene> {
    (
        (-8.0..8.0f64, -8.0..8.0f64),
        (-8.0..8.0f64, -8.0..8.0f64),
        prop_oneof![Just(0.0), Just(0.4), 0.0..0.6f64],
        prop::collection::vec((arb_shape(), 0.1..0.9f64, -2.0..2.0f64), 0..6),
    )
        .prop_filter("S and T apart", |(s, t, _, _)| {
            libm::hypot(s.0 - t.0, s.1 - t.1) > 2.0
        })
        .prop_map(move |(s, t, d_ref, candidates)| {
            let (s, t) = (Vec2::new(s.0, s.1), Vec2::new(t.0, t.1));
            let normal = (t - s).perp() * (1.0 / (t - s).norm());
            let mut kept: Vec<(Obstacle, Vec2, f64)> = Vec::new();
            for (shape, f, lateral) in candidates {
                let c = s + (t - s) * f + normal * lateral;
                let (o, r) = build(&shape, c, d_ref);
                let r = r + d_ref;
                let clear = (s - c).norm() > r + 0.2
                    && (t - c).norm() > r + 0.2
                    && kept
                        .iter()
                        .all(|(_, c2, r2)| (c - *c2).norm() > r + r2 + 0.2);
                if clear && latch_can_arm(&o) && (!for_bug2 || match_is_unambiguous(&o, s, t)) {
                    kept.push((o, c, r));
                }
            }
            Scene {
                start: s,
                target: t,
                obstacles: kept.into_iter().map(|(o, _, _)| o).collect(),
            }
        })
}

fn distance(scene: &Scene) -> f64 {
    (scene.target - scene.start).norm()
}

/// Whether the stored point's latch arms wherever H lies on the curve: the robot must
/// get farther than ARM_RADIUS from H, and a convex region's extent along the inward
/// normal at H is at least its width. A smaller curve never closes its loop (Bug1 runs
/// out of steps), a limit of the primitive's radius that both algorithms' scenes
/// respect.
fn latch_can_arm(o: &Obstacle) -> bool {
    width(o) > ARM_RADIUS + DS
}

fn met(run: &Run) -> Vec<usize> {
    let mut m: Vec<usize> = run.hits.iter().map(|h| h.0).collect();
    m.sort_unstable();
    m.dedup();
    m
}

/// The deepest a segment goes into an obstacle's followed region: the minimum of the
/// signed distance along it (negative = inside). The signed distance from a convex set
/// is a convex function, so its restriction to a segment is too, and a ternary search
/// finds the minimum; this is independent of the harness's hit detection.
fn deepest(o: &Obstacle, a: Vec2, b: Vec2) -> f64 {
    let f = |u: f64| o.signed_distance(a + (b - a) * u);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..100 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if f(m1) <= f(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
}

/// The robot never goes inside an obstacle: no straight leg enters a followed region
/// (beyond rounding), and every hit and leave point lies on its obstacle's curve.
fn never_inside(scene: &Scene, run: &Run) -> Result<(), TestCaseError> {
    for (j, &(a, b)) in run.legs.iter().enumerate() {
        for (i, o) in scene.obstacles.iter().enumerate() {
            let depth = deepest(o, a, b);
            prop_assert!(
                depth >= -1e-9,
                "leg {} ({:?} -> {:?}) goes {} m into obstacle {}",
                j,
                a,
                b,
                -depth,
                i
            );
        }
    }
    for &(i, h) in &run.hits {
        prop_assert!(
            scene.obstacles[i].signed_distance(h).abs() <= 1e-9,
            "hit {:?} off curve {}",
            h,
            i
        );
    }
    for &l in &run.leaves {
        let on = scene
            .obstacles
            .iter()
            .any(|o| o.signed_distance(l).abs() <= 1e-9);
        prop_assert!(on, "leave point {:?} on no curve", l);
    }
    Ok(())
}

fn check_bug1(scene: &Scene) -> Result<(), TestCaseError> {
    let run = bug1(scene, DS);
    let d = distance(scene);
    never_inside(scene, &run)?;
    prop_assert_eq!(run.outcome, Outcome::Reached, "{:?}", run);
    let met = met(&run);
    prop_assert_eq!(met.len(), run.hits.len(), "an obstacle was hit twice");
    let sum_p: f64 = met.iter().map(|&i| scene.obstacles[i].curve_length()).sum();
    let upper = d + 1.5 * sum_p;
    prop_assert!(
        run.path_length <= upper + tolerance(upper, &run),
        "Bug1 path {} > D + 1.5 sum p = {}",
        run.path_length,
        upper
    );
    // Per obstacle: at least once round (less the match radius), at most 1.5 times.
    for &i in &met {
        let p = scene.obstacles[i].curve_length();
        let f = run.followed[i];
        prop_assert!(f <= 1.5 * p + tolerance(p, &run), "followed {} of {}", f, p);
        prop_assert!(f >= p - 2.0 * DS, "followed {} of {}", f, p);
    }
    // The lower bound: P >= D + sum p (less the steps).
    prop_assert!(run.path_length >= d + sum_p - tolerance(d + sum_p, &run));
    // Leave points are the loops' closest points, and the distances decrease.
    let dist = |p: Vec2| (scene.target - p).norm();
    let mut last = d;
    for (j, (hit, leave)) in run.hits.iter().zip(&run.leaves).enumerate() {
        prop_assert!((dist(*leave) - run.loop_minimum[j]).abs() <= 2.0 * DS);
        prop_assert!(dist(hit.1) <= last + 1e-9);
        prop_assert!(dist(*leave) <= dist(hit.1) + 1e-9);
        last = dist(*leave);
    }
    Ok(())
}

fn check_bug2(scene: &Scene) -> Result<(), TestCaseError> {
    let run = bug2(scene, DS);
    let d = distance(scene);
    never_inside(scene, &run)?;
    prop_assert_eq!(run.outcome, Outcome::Reached, "{:?}", run);
    let met = met(&run);
    let sum: f64 = met
        .iter()
        .map(|&i| {
            let o = &scene.obstacles[i];
            o.crossings(scene.start, scene.target) as f64 * o.curve_length() / 2.0
        })
        .sum();
    let upper = d + sum;
    prop_assert!(
        run.path_length <= upper + tolerance(upper, &run),
        "Bug2 path {} > D + sum n p / 2 = {}",
        run.path_length,
        upper
    );
    // Convex obstacles: at most once round each, and D + sum p.
    for &i in &met {
        let p = scene.obstacles[i].curve_length();
        prop_assert!(run.followed[i] <= p + tolerance(p, &run));
    }
    // Hit and leave points on the M-line (to rounding: Bug2 moves along it and leaves
    // exactly where the curve crosses it), leave points closer than their hit points;
    // the hit and leave distances strictly decrease.
    let dist = |p: Vec2| (scene.target - p).norm();
    let dir = (scene.target - scene.start) * (1.0 / d);
    let off_m_line = |p: Vec2| dir.cross(p - scene.start).abs();
    for hit in &run.hits {
        prop_assert!(off_m_line(hit.1) <= 1e-9, "hit {:?} off the M-line", hit);
    }
    let mut last = d;
    for (hit, leave) in run.hits.iter().zip(&run.leaves) {
        prop_assert!(
            off_m_line(*leave) <= 1e-9,
            "leave {:?} off the M-line",
            leave
        );
        prop_assert!(dist(hit.1) < last + 1e-9 && dist(*leave) < dist(hit.1));
        last = dist(*leave);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn bug1_path_is_at_most_d_plus_one_and_a_half_perimeters(scene in arb_scene(false)) {
        check_bug1(&scene)?;
    }

    #[test]
    fn bug2_path_is_at_most_d_plus_half_the_crossings_times_the_perimeters(scene in arb_scene(true)) {
        check_bug2(&scene)?;
    }
}

#[test]
fn empty_scene_both_go_straight() {
    let scene = Scene {
        start: Vec2::new(-3.0, 1.0),
        target: Vec2::new(4.0, -2.5),
        obstacles: vec![],
    };
    for run in [bug1(&scene, DS), bug2(&scene, DS)] {
        assert_eq!(run.outcome, Outcome::Reached);
        assert!((run.path_length - distance(&scene)).abs() < 1e-9);
        assert!(run.hits.is_empty());
    }
}

#[test]
fn one_box_on_the_m_line() {
    for d_ref in [0.0, 0.4] {
        for angle in [0.0, 0.3, 0.785, 1.2] {
            let scene = Scene {
                start: Vec2::new(-6.0, 0.1),
                target: Vec2::new(6.0, -0.2),
                obstacles: vec![Obstacle::rectangle(Vec2::ZERO, [2.0, 3.0], angle, d_ref)],
            };
            let p = scene.obstacles[0].curve_length();
            let d = distance(&scene);
            let (r1, r2) = (bug1(&scene, DS), bug2(&scene, DS));
            assert_eq!(
                (r1.outcome, r2.outcome),
                (Outcome::Reached, Outcome::Reached)
            );
            assert_eq!((r1.hits.len(), r2.hits.len()), (1, 1));
            assert!(
                r1.path_length <= d + 1.5 * p + tolerance(d + 1.5 * p, &r1),
                "{}",
                r1.path_length
            );
            assert!(r1.path_length >= d + p - 2.0 * DS);
            assert!(
                r2.path_length <= d + p + tolerance(d + p, &r2),
                "{}",
                r2.path_length
            );
        }
    }
}

#[test]
fn target_inside_a_box_is_unreachable_for_both() {
    // T inside a convex obstacle (a degenerate "ring"): Bug1 finds the line from Q to T
    // blocked after one loop and a half at most; Bug2 comes back to H.
    let scene = Scene {
        start: Vec2::new(-6.0, 0.0),
        target: Vec2::new(0.2, 0.1),
        obstacles: vec![Obstacle::rectangle(Vec2::ZERO, [3.0, 2.0], 0.4, 0.4)],
    };
    let p = scene.obstacles[0].curve_length();
    let r1 = bug1(&scene, DS);
    assert_eq!(r1.outcome, Outcome::Unreachable);
    assert!(
        r1.followed[0] >= p - 2.0 * DS && r1.followed[0] <= 1.5 * p + 4.0 * DS,
        "{}",
        r1.followed[0]
    );
    assert_eq!(bug2(&scene, DS).outcome, Outcome::Unreachable);
}

#[test]
fn bug2_short_chord_is_a_false_unreachable() {
    // The M-line clips a corner of the box with a chord of about 0.3 m: the robot, on
    // its way round to the far crossing, passes within MATCH_RADIUS of H and Bug2's
    // "back at H" fires before it gets there. Bug1 is unaffected. This is why Bug2's
    // random scenes leave such obstacles out (`match_is_unambiguous`).
    let scene = Scene {
        start: Vec2::new(-6.0, 0.0),
        target: Vec2::new(6.0, 0.0),
        obstacles: vec![Obstacle::rectangle(
            Vec2::new(0.0, -1.27),
            [2.0, 2.0],
            0.785,
            0.0,
        )],
    };
    let chord = scene.obstacles[0].chord(scene.start, scene.target);
    assert!(chord > 0.0 && chord < MATCH_RADIUS, "chord {chord}");
    assert!(!match_is_unambiguous(
        &scene.obstacles[0],
        scene.start,
        scene.target
    ));
    assert_eq!(bug2(&scene, DS).outcome, Outcome::Unreachable);
    assert_eq!(bug1(&scene, DS).outcome, Outcome::Reached);
}
