//! The idealised harness: a kinematic point robot on exact geometry, for proving the
//! algorithm layer against the classical path bounds (docs/survey.md, "The idealised
//! harness").
//!
//! **Why it exists.** The bounds of Bug1 (path <= D + 1.5 sum p_i) and Bug2 (path <= D +
//! sum n_i p_i / 2) are theorems about a point that moves *exactly* on an obstacle's
//! boundary and notices a hit *exactly* where its straight line meets it. The full robot
//! (dynamics, RANSAC, corner arcs, a disc body) follows a wobbly curve at about d_ref
//! from the wall, so there the bounds can only be regression indicators with slack.
//! Here they can be asserted to within rounding and the step size.
//!
//! **What it is.** Convex obstacles ([`Obstacle`]) whose *followed curve* is the exact
//! offset at distance `d_ref` of a convex polygon (straight edges pushed out, joined by
//! circular arcs of radius `d_ref` at the vertices; the polygon itself for `d_ref = 0`);
//! its length is the polygon's perimeter plus `2 pi d_ref`. The robot moves in steps of
//! at most `ds` (1 cm in the tests): straight towards the target, stopping exactly where
//! the step meets a followed curve ([`Obstacle::entry`]), or along a curve by arclength.
//!
//! **What is under test.** [`tangentbug`] drives TangentBug with the core's range
//! primitives (endpoints, node choice, h tracker, boundary half). [`bug1`] and [`bug2`] drive the *procedures* of Lumelsky and
//! Stepanov's Bug1 and Bug2 (original semantics) with the core's shared primitives,
//! [`MLineCrossing`], [`StoredPoint`] and [`Arclength`], doing the bookkeeping, so that a
//! wrong primitive breaks a bound. They are self-contained procedures, not the robot
//! controllers: those are checked separately by the scenario tests on the full robot.
//!
//! The primitives' radii are the full robot's (a stored point matches within
//! [`MATCH_RADIUS`] once the robot has been [`ARM_RADIUS`] away). Two consequences
//! that scenes must respect: a followed region must be wider than [`ARM_RADIUS`], or
//! the latch may never arm and Bug1's loop never closes; and for Bug2 the M-line's chord
//! through an obstacle must be longer than `2 MATCH_RADIUS` (and the region wider than
//! [`MATCH_RADIUS`]), otherwise the match with H can fire before the leave point (a
//! false "unreachable") — as it would on the robot. Bug1 is not subject to the second
//! rule: the match only starts its last stretch to H, which it ends on H's curve
//! parameter.
//!
//! The harness computes in the core's own [`Real`] and vectors ([`Vec2`]), since what it
//! drives are the core's primitives: `f64` in the default build, where its bounds are
//! asserted; only the range casts go through the simulator's `f64` geometry. (Under the
//! feature `f32` it builds, but its tolerances of 1e-9 m are below `f32`'s resolution.)
//!
//! [`MATCH_RADIUS`]: bugnav_core::algorithms::primitives::MATCH_RADIUS
//! [`ARM_RADIUS`]: bugnav_core::algorithms::primitives::ARM_RADIUS

use bugnav_core::algorithms::primitives::{Arclength, MLineCrossing, StoredPoint};
use bugnav_core::algorithms::range::{Decision, LiveRing, Waypoints, decide};
use bugnav_core::algorithms::tangentbug::{Boundary, BoundaryStep, HTracker};
use bugnav_core::real::{self, Real, from_f64};
use bugnav_core::sensors::{BODY_RADIUS, MAX_RANGE, ring_angle};
use bugnav_core::{Observation, Range, Side, TargetReading, Vec2};

use crate::geometry::{Ray, Segment, ray_segment};

/// A point within this distance of a followed curve is on it, m (the harness's points
/// are on it to rounding, about 1e-15 m).
pub const ON_CURVE: Real = 1e-9;
/// A direction within this angle of a curve's tangent grazes it, rad.
pub const GRAZE: Real = 1e-12;

/// A convex obstacle: a convex polygon and the distance `d_ref` at which it is followed.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Vertices, anticlockwise.
    vertices: Vec<Vec2>,
    d_ref: Real,
    /// Curve parameter at the start of each edge piece; the arc at vertex i+1 follows it.
    edge_start: Vec<Real>,
    length: Real,
}

impl Obstacle {
    /// The convex polygon `vertices` (either orientation), followed at `d_ref` >= 0.
    ///
    /// ```
    /// use bugnav_sim::idealised::Obstacle;
    /// use bugnav_core::Vec2;
    /// let sq = Obstacle::new(vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0),
    ///                            Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)], 0.5);
    /// assert!((sq.curve_length() - (4.0 + core::f64::consts::PI)).abs() < 1e-12);
    /// assert!((sq.point_at(0.0) - Vec2::new(0.0, -0.5)).norm() < 1e-12);
    /// ```
    pub fn new(mut vertices: Vec<Vec2>, d_ref: Real) -> Self {
        assert!(vertices.len() >= 3 && d_ref >= 0.0);
        let n = vertices.len();
        let area: Real = (0..n)
            .map(|i| vertices[i].cross(vertices[(i + 1) % n]))
            .sum();
        if area < 0.0 {
            vertices.reverse();
        }
        let mut o = Obstacle {
            vertices,
            d_ref,
            edge_start: Vec::new(),
            length: 0.0,
        };
        let mut s = 0.0;
        for i in 0..n {
            assert!(o.turn(i) >= 0.0, "not convex at vertex {}", (i + 1) % n);
            o.edge_start.push(s);
            s += o.edge(i).norm() + d_ref * o.turn(i);
        }
        o.length = s;
        o
    }

    /// A `size` rectangle centred at `center`, turned by `angle`, followed at `d_ref`.
    pub fn rectangle(center: Vec2, size: [Real; 2], angle: Real, d_ref: Real) -> Self {
        let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
        let v = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            .map(|(x, y)| center + Vec2::new(x, y).rotated(angle));
        Obstacle::new(v.to_vec(), d_ref)
    }

    fn n(&self) -> usize {
        self.vertices.len()
    }
    fn v(&self, i: usize) -> Vec2 {
        self.vertices[i % self.n()]
    }
    fn edge(&self, i: usize) -> Vec2 {
        self.v(i + 1) - self.v(i)
    }
    /// Outward unit normal of edge i (anticlockwise polygon: the edge turned clockwise).
    fn normal(&self, i: usize) -> Vec2 {
        let e = self.edge(i);
        Vec2::new(e.y, -e.x) * (1.0 / e.norm())
    }
    /// Exterior angle at vertex i+1 (between the normals of edges i and i+1), rad.
    fn turn(&self, i: usize) -> Real {
        let (a, b) = (self.normal(i), self.normal(i + 1));
        real::atan2(a.cross(b), a.dot(b))
    }

    /// The length of the followed curve, `p_i` of the bounds: perimeter + 2 pi d_ref.
    pub fn curve_length(&self) -> Real {
        self.length
    }

    /// The polygon's vertices, anticlockwise.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// The followed distance from the polygon.
    pub fn d_ref(&self) -> Real {
        self.d_ref
    }

    /// The point of the followed curve at arclength `s` (any real; taken modulo the
    /// length), anticlockwise from the start of the offset of edge 0.
    pub fn point_at(&self, s: Real) -> Vec2 {
        let s = s.rem_euclid(self.length);
        let i = self
            .edge_start
            .iter()
            .rposition(|&e| e <= s)
            .unwrap_or_default();
        let along = s - self.edge_start[i];
        let len = self.edge(i).norm();
        let n = self.normal(i);
        if along <= len {
            return self.v(i) + self.edge(i) * (along / len) + n * self.d_ref;
        }
        // On the arc around vertex i+1, turned (along - len) / d_ref from n.
        let a = (along - len) / self.d_ref;
        self.v(i + 1) + n.rotated(a) * self.d_ref
    }

    /// The curve parameter `step` (at most) on from `s` in the direction `sense` (+1
    /// anticlockwise), stopping at the next vertex or arc end so that every step lies on
    /// one piece of the curve (its chord is then its arclength, to rounding) and the
    /// vertices are visited.
    pub fn advance(&self, s: Real, sense: Real, step: Real) -> Real {
        let u = s.rem_euclid(self.length);
        let mut breaks: Vec<Real> = Vec::with_capacity(2 * self.n() + 1);
        for i in 0..self.n() {
            breaks.push(self.edge_start[i]);
            breaks.push(self.edge_start[i] + self.edge(i).norm());
        }
        breaks.push(self.length);
        let room = breaks
            .iter()
            .map(|&b| if sense > 0.0 { b - u } else { u - b })
            .chain(breaks.iter().map(|&b| {
                if sense > 0.0 {
                    b + self.length - u
                } else {
                    u + self.length - b
                }
            }))
            .filter(|&r| r > 1e-12)
            .fold(Real::INFINITY, Real::min);
        s + sense * step.min(room)
    }

    /// Signed distance from the followed curve: negative inside the followed region.
    pub fn signed_distance(&self, x: Vec2) -> Real {
        let n = self.n();
        let seg = |i: usize| {
            let (a, e) = (self.v(i), self.edge(i));
            let u = (e.dot(x - a) / e.norm2()).clamp(0.0, 1.0);
            (x - (a + e * u)).norm()
        };
        let nearest = (0..n).map(seg).fold(Real::INFINITY, Real::min);
        let inside = (0..n).all(|i| self.edge(i).cross(x - self.v(i)) > 0.0);
        if inside {
            -nearest - self.d_ref
        } else {
            nearest - self.d_ref
        }
    }

    /// The pieces of the curve that pass within [`ON_CURVE`] of `x`, each with its
    /// outward normal at `x`, and the nearest point's curve parameter: one piece inside
    /// an edge or an arc, two where they meet (one normal for `d_ref > 0`, where the
    /// curve is smooth; the two edges' normals at a vertex of the bare polygon).
    fn pieces_at(&self, x: Vec2) -> (Vec<Vec2>, Option<(Real, Real)>) {
        let mut normals = Vec::new();
        let mut nearest: Option<(Real, Real)> = None;
        let mut offer = |dist: Real, s: Real, n: Vec2, normals: &mut Vec<Vec2>| {
            if dist <= ON_CURVE {
                normals.push(n);
            }
            if nearest.is_none_or(|(d, _)| dist < d) {
                nearest = Some((dist, s));
            }
        };
        for i in 0..self.n() {
            let (n, e) = (self.normal(i), self.edge(i));
            let p0 = self.v(i) + n * self.d_ref;
            let u = (e.dot(x - p0) / e.norm2()).clamp(0.0, 1.0);
            let dist = (x - (p0 + e * u)).norm();
            offer(dist, self.edge_start[i] + u * e.norm(), n, &mut normals);
            if self.d_ref > 0.0 {
                let c = self.v(i + 1);
                let w = x - c;
                let ang = real::atan2(n.cross(w), n.dot(w)).clamp(0.0, self.turn(i));
                let radial = n.rotated(ang);
                let dist = (x - (c + radial * self.d_ref)).norm();
                offer(
                    dist,
                    self.edge_start[i] + e.norm() + ang * self.d_ref,
                    radial,
                    &mut normals,
                );
            }
        }
        (normals, nearest)
    }

    /// True if going from the curve point `x` along `dir` immediately enters the
    /// followed region: `dir` points strictly inwards (by more than [`GRAZE`] rad) across
    /// every piece of the curve at `x`. At a vertex of the bare polygon that is "inside
    /// the corner's cone", the intersection of the two edges' half-planes; a direction
    /// along an edge, or tangent to an arc, grazes and does not enter. By convexity a
    /// ray from a boundary point that does not enter at once never enters.
    pub fn enters_at(&self, x: Vec2, dir: Vec2) -> bool {
        let (normals, _) = self.pieces_at(x);
        let u = dir * (1.0 / dir.norm().max(1e-300));
        !normals.is_empty() && normals.iter().all(|n| u.dot(*n) < -GRAZE)
    }

    /// True if going from the curve point `x` towards `towards` immediately enters the
    /// followed region (Lumelsky's "the line to T enters the obstacle at this point"):
    /// [`Obstacle::enters_at`].
    pub fn blocks(&self, x: Vec2, towards: Vec2) -> bool {
        self.enters_at(x, towards - x)
    }

    /// Where the straight move from `a` to `b` first enters the followed region through
    /// its curve: the fraction `t` in [0, 1] of the move and the curve parameter there.
    /// Exact (line against segments and circles). A move that starts on the curve
    /// (within [`ON_CURVE`]) is decided at its start by [`Obstacle::enters_at`]: it
    /// enters at `t = 0`, or (convexity) not at all; so no step can slip in through the
    /// point it starts from, a vertex included.
    ///
    /// ```
    /// use bugnav_sim::idealised::Obstacle;
    /// use bugnav_core::Vec2;
    /// let sq = Obstacle::new(vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0),
    ///                            Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)], 0.0);
    /// // From the vertex (1, 0): into the corner's cone is a hit at once ...
    /// assert_eq!(sq.entry(Vec2::new(1.0, 0.0), Vec2::new(0.5, 0.5)).map(|e| e.0), Some(0.0));
    /// // ... along an edge or out of the cone is not.
    /// assert_eq!(sq.entry(Vec2::new(1.0, 0.0), Vec2::new(1.0, 0.9)), None);
    /// assert_eq!(sq.entry(Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.5)), None);
    /// // From outside: where the edge is met.
    /// let (t, s) = sq.entry(Vec2::new(0.5, -1.0), Vec2::new(0.5, 1.0)).unwrap();
    /// assert!((t - 0.5).abs() < 1e-12 && (s - 0.5).abs() < 1e-12);
    /// ```
    pub fn entry(&self, a: Vec2, b: Vec2) -> Option<(Real, Real)> {
        let dir = b - a;
        let (normals, nearest) = self.pieces_at(a);
        if !normals.is_empty() {
            return self
                .enters_at(a, dir)
                .then(|| (0.0, nearest.map_or(0.0, |n| n.1)));
        }
        let mut best: Option<(Real, Real)> = None;
        let mut offer = |t: Real, s: Real| {
            if (0.0..=1.0).contains(&t) && best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, s));
            }
        };
        for i in 0..self.n() {
            let n = self.normal(i);
            let e = self.edge(i);
            if dir.dot(n) < 0.0 {
                let p0 = self.v(i) + n * self.d_ref;
                // a + t dir = p0 + u e
                let den = dir.cross(e);
                if den.abs() > 1e-300 {
                    let w = p0 - a;
                    let t = w.cross(e) / den;
                    let u = w.cross(dir) / den;
                    if (0.0..=1.0).contains(&u) {
                        offer(t, self.edge_start[i] + u * e.norm());
                    }
                }
            }
            if self.d_ref > 0.0 {
                let c = self.v(i + 1);
                let m = a - c;
                let (qa, qb, qc) = (
                    dir.norm2(),
                    2.0 * m.dot(dir),
                    m.norm2() - self.d_ref * self.d_ref,
                );
                let disc = qb * qb - 4.0 * qa * qc;
                if disc >= 0.0 && qa > 0.0 {
                    let t = (-qb - disc.sqrt()) / (2.0 * qa);
                    let w = (a + dir * t - c) * (1.0 / self.d_ref);
                    let from = self.normal(i);
                    let ang = real::atan2(from.cross(w), from.dot(w));
                    if ang >= 0.0 && ang <= self.turn(i) {
                        offer(t, self.edge_start[i] + e.norm() + ang * self.d_ref);
                    }
                }
            }
        }
        best
    }

    /// How many times the segment `a`-`b` crosses the followed curve (0 or 2 for a
    /// segment with both ends outside; 1 if an end is inside): `n_i` of Bug2's bound.
    pub fn crossings(&self, a: Vec2, b: Vec2) -> usize {
        usize::from(self.entry(a, b).is_some()) + usize::from(self.entry(b, a).is_some())
    }

    /// The length of the segment `a`-`b` inside the followed region, m.
    pub fn chord(&self, a: Vec2, b: Vec2) -> Real {
        match (self.entry(a, b), self.entry(b, a)) {
            (Some((t0, _)), Some((t1, _))) => ((1.0 - t1 - t0) * (b - a).norm()).max(0.0),
            _ => 0.0,
        }
    }
}

/// A scene: start, target, convex obstacles whose followed regions neither overlap nor
/// contain the start or the target.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// S.
    pub start: Vec2,
    /// T.
    pub target: Vec2,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The robot is at T.
    Reached,
    /// The procedure's own test concluded that T cannot be reached.
    Unreachable,
    /// The harness's step budget ran out (a procedure gone wrong).
    StepLimit,
}

/// What a run did, for the bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// How it ended.
    pub outcome: Outcome,
    /// Total path length, m.
    pub path_length: Real,
    /// Each hit: (obstacle index, hit point).
    pub hits: Vec<(usize, Vec2)>,
    /// Each leave point.
    pub leaves: Vec<Vec2>,
    /// Arclength moved along each obstacle's curve, m (index as in the scene).
    pub followed: Vec<Real>,
    /// Bug1: for each hit, the smallest d(x, T) seen on its full loop.
    pub loop_minimum: Vec<Real>,
    /// Each straight leg towards T, (from, to): the moves that hit detection guards.
    pub legs: Vec<(Vec2, Vec2)>,
}

/// The straight move towards T: steps of at most `ds` until T or a hit. Returns the
/// obstacle hit and its curve parameter, or None at T.
fn to_target(scene: &Scene, x: &mut Vec2, ds: Real, run: &mut Run) -> Option<(usize, Real)> {
    let from = *x;
    let hit = straight_until_hit(scene, x, ds, run);
    run.legs.push((from, *x));
    hit
}

fn straight_until_hit(
    scene: &Scene,
    x: &mut Vec2,
    ds: Real,
    run: &mut Run,
) -> Option<(usize, Real)> {
    let t = scene.target;
    while (t - *x).norm() > 0.0 {
        let rest = (t - *x).norm();
        let next = if rest <= ds {
            t
        } else {
            *x + (t - *x) * (ds / rest)
        };
        let hit = scene
            .obstacles
            .iter()
            .enumerate()
            .filter_map(|(i, o)| o.entry(*x, next).map(|(f, s)| (f, i, s)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match hit {
            Some((f, i, s)) => {
                let h = *x + (next - *x) * f;
                run.path_length += (h - *x).norm();
                *x = h;
                run.hits.push((i, h));
                return Some((i, s));
            }
            None => {
                run.path_length += (next - *x).norm();
                *x = next;
            }
        }
    }
    None
}

fn new_run(scene: &Scene) -> Run {
    Run {
        outcome: Outcome::StepLimit,
        path_length: 0.0,
        hits: Vec::new(),
        leaves: Vec::new(),
        followed: vec![0.0; scene.obstacles.len()],
        loop_minimum: Vec::new(),
        legs: Vec::new(),
    }
}

/// Most hits a run may make before the harness gives up.
const MAX_HITS: usize = 100;

/// Bug1 (Lumelsky and Stepanov), original semantics, anticlockwise: at a hit H go all
/// the way round, remembering the closest point Q to T and the arclength to it; back at
/// H (a [`StoredPoint`] match, then on to H itself, within a step), go to Q the
/// shorter way, measured by [`Arclength`]; leave towards T, or stop as unreachable if
/// that line enters the obstacle at Q.
///
/// ```
/// use bugnav_sim::idealised::{Obstacle, Outcome, Scene, bug1};
/// use bugnav_core::Vec2;
/// let scene = Scene { start: Vec2::new(-5.0, 0.0), target: Vec2::new(5.0, 0.0),
///     obstacles: vec![Obstacle::rectangle(Vec2::new(0.0, 0.5), [2.0, 2.0], 0.0, 0.0)] };
/// let run = bug1(&scene, 0.01);
/// assert_eq!(run.outcome, Outcome::Reached);
/// // 8 m of straight legs, once round the 8 m square, then 3 m on to Q = (1, 0).
/// assert!((run.path_length - (8.0 + 8.0 + 3.0)).abs() < 0.03);
/// ```
pub fn bug1(scene: &Scene, ds: Real) -> Run {
    let mut run = new_run(scene);
    let mut x = scene.start;
    let d = |p: Vec2| (scene.target - p).norm();
    while run.hits.len() < MAX_HITS {
        let Some((k, mut s)) = to_target(scene, &mut x, ds, &mut run) else {
            run.outcome = Outcome::Reached;
            return run;
        };
        let o = &scene.obstacles[k];
        let cap = 3.0 * o.curve_length() + 10.0;
        // CIRCUMNAVIGATE: the registers R1 (Q, d(Q)), R2 (arclength since H), R3.
        let mut h = StoredPoint::new(x);
        let mut r2 = Arclength::starting_at(x);
        let (mut q_d, mut r2_at_q) = (d(x), 0.0);
        // Once the match fires: the curve parameter of H itself, unwrapped, so that
        // arriving there is `s == s_end` and not a modulo that rounding can flip from
        // "just before H" (0) to "just past H" (a whole loop more).
        let mut s_end: Option<Real> = None;
        let s_h = s;
        loop {
            // The match says "near H" (within MATCH_RADIUS); the original's "back at H"
            // is H itself, which the harness reaches exactly, as it detects hits.
            let step = match s_end {
                Some(e) if e - s <= 1e-12 => break,
                Some(e) => ds.min(e - s),
                None => ds,
            };
            s = o.advance(s, 1.0, step);
            let next = o.point_at(s);
            run.path_length += (next - x).norm();
            run.followed[k] += (next - x).norm();
            x = next;
            r2.update(x);
            if d(x) < q_d {
                q_d = d(x);
                r2_at_q = r2.length;
            }
            if h.update(x) && s_end.is_none() {
                s_end = Some(s + (s_h - s).rem_euclid(o.curve_length()));
            }
            if r2.length > cap {
                return run; // StepLimit: the loop never closed
            }
        }
        run.loop_minimum.push(q_d);
        let p = r2.length;
        let r3 = p - r2_at_q;
        // RETURN the shorter way: forward p - R3, or back R3.
        let (way, sense) = if p - r3 <= r3 {
            (p - r3, 1.0)
        } else {
            (r3, -1.0)
        };
        let mut ret = Arclength::starting_at(x);
        while ret.length < way {
            s = o.advance(s, sense, ds.min(way - ret.length));
            let next = o.point_at(s);
            run.path_length += (next - x).norm();
            run.followed[k] += (next - x).norm();
            x = next;
            let before = ret.length;
            ret.update(x);
            if ret.length - before < 1e-12 {
                break;
            }
        }
        // At L: the reachability test.
        run.leaves.push(x);
        if o.blocks(x, scene.target) {
            run.outcome = Outcome::Unreachable;
            return run;
        }
    }
    run
}

/// The curve parameter in `[s0, s1]` where the M-line's offset changes sign (it does, or
/// is 0 at an end): bisection, to rounding.
fn crossing(m_line: &MLineCrossing, o: &Obstacle, mut s0: Real, mut s1: Real) -> Real {
    let e0 = m_line.offset(o.point_at(s0));
    if e0 == 0.0 {
        return s0;
    }
    for _ in 0..100 {
        let mid = 0.5 * (s0 + s1);
        if mid == s0 || mid == s1 {
            break;
        }
        if m_line.offset(o.point_at(mid)) * e0 > 0.0 {
            s0 = mid;
        } else {
            s1 = mid;
        }
    }
    s1
}

/// Bug2 (Lumelsky and Stepanov), original semantics, anticlockwise: at a hit H follow
/// the curve until the M-line is met ([`MLineCrossing`], by sign change only) at a
/// point Q closer to T than H from which the line to T does not enter the obstacle;
/// leave there. Back at H ([`StoredPoint`]) without leaving: unreachable.
///
/// ```
/// use bugnav_sim::idealised::{Obstacle, Outcome, Scene, bug2};
/// use bugnav_core::Vec2;
/// let scene = Scene { start: Vec2::new(-5.0, 0.0), target: Vec2::new(5.0, 0.0),
///     obstacles: vec![Obstacle::rectangle(Vec2::new(0.0, 0.5), [2.0, 2.0], 0.0, 0.0)] };
/// let run = bug2(&scene, 0.01);
/// assert_eq!(run.outcome, Outcome::Reached);
/// // Down 0.5 m, across 2 m, up 0.5 m to the M-line at (1, 0).
/// assert!((run.path_length - (8.0 + 3.0)).abs() < 0.03);
/// ```
pub fn bug2(scene: &Scene, ds: Real) -> Run {
    let mut run = new_run(scene);
    let mut x = scene.start;
    let d = |p: Vec2| (scene.target - p).norm();
    let mut m_line = MLineCrossing::new(scene.start, scene.target, 0.0);
    'legs: while run.hits.len() < MAX_HITS {
        let Some((k, mut s)) = to_target(scene, &mut x, ds, &mut run) else {
            run.outcome = Outcome::Reached;
            return run;
        };
        let o = &scene.obstacles[k];
        let cap = 3.0 * o.curve_length() + 10.0;
        let mut h = StoredPoint::new(x);
        let d_h = d(x);
        m_line.reset();
        m_line.update(x);
        let mut along = 0.0;
        while along < cap {
            let (s_prev, x_prev) = (s, x);
            s = o.advance(s, 1.0, ds);
            x = o.point_at(s);
            if m_line.update(x) {
                // The sign change says the line was crossed during this step; Bug2 leaves
                // *on* the M-line, so that the next leg runs along it, and not from up to
                // a step beside it (a leg that could clip an obstacle the M-line misses).
                // The step lies on one piece of the curve: bisect its parameter.
                let x_cross = o.point_at(crossing(&m_line, o, s_prev, s));
                if d(x_cross) < d_h && !o.blocks(x_cross, scene.target) {
                    let step = (x_cross - x_prev).norm();
                    run.path_length += step;
                    run.followed[k] += step;
                    x = x_cross;
                    run.leaves.push(x);
                    continue 'legs;
                }
            }
            along += (x - x_prev).norm();
            run.path_length += (x - x_prev).norm();
            run.followed[k] += (x - x_prev).norm();
            if h.update(x) {
                run.outcome = Outcome::Unreachable;
                return run;
            }
        }
        return run; // StepLimit
    }
    run
}

/// Where TangentBug's motion to goal heads from `x`: T, or the best node's clearance
/// point (`d_ref + 0.1` beside it), with the h tracker fed.
fn mtg_aim(
    scene: &Scene,
    x: Vec2,
    step: u32,
    d_ref: Real,
    h: &mut HTracker,
    trapped: &mut bool,
    side: &mut Side,
) -> Vec2 {
    if *trapped {
        return scene.target;
    }
    let ring = ring_at(scene, x);
    let obs = observe(scene, x, &ring, step);
    let clearance = d_ref + 0.1;
    match decide(
        &LiveRing::of(&obs),
        scene.target,
        Waypoints::Tangent { clearance },
    ) {
        Decision::Goal => {
            h.trapped(obs.target.range, H_STALL_STEPS);
            scene.target
        }
        Decision::Node {
            aim,
            h: hv,
            wall_side,
            ..
        } => {
            *side = wall_side;
            if h.trapped(hv, H_STALL_STEPS) {
                *trapped = true;
                scene.target
            } else {
                aim
            }
        }
        Decision::Blocked => {
            *trapped = true;
            scene.target
        }
    }
}

/// Steps without a new minimum of h after which it has stopped decreasing.
const H_STALL_STEPS: Real = 30.0;

/// Rays of the idealised TangentBug's ring: 360, a degree apart.
pub const TANGENT_RAYS: usize = 360;

/// What the range sensor of the idealised robot sees from `x`: [`TANGENT_RAYS`] exact
/// casts against the obstacles' walls (the polygons, not their followed curves), to the
/// core's [`MAX_RANGE`] counted, as on the robot, from a body surface
/// [`BODY_RADIUS`] out (so that the core's endpoints land on the walls exactly).
fn ring_at(scene: &Scene, x: Vec2) -> Vec<Range> {
    (0..TANGENT_RAYS)
        .map(|j| {
            let dir = Vec2::from_angle(ring_angle(j, TANGENT_RAYS));
            // Cast in the simulator's geometry (f64), the reading in the core's `Real`.
            let ray = Ray {
                origin: x.into(),
                dir: dir.into(),
            };
            let t = scene
                .obstacles
                .iter()
                .flat_map(|o| {
                    let v = o.vertices();
                    (0..v.len())
                        .map(move |i| Segment::new(v[i].into(), v[(i + 1) % v.len()].into()))
                })
                .filter_map(|seg| ray_segment(&ray, &seg))
                .fold(f64::INFINITY, f64::min);
            let r = from_f64(t) - BODY_RADIUS;
            if r <= MAX_RANGE {
                Range::Hit(r.max(0.0))
            } else {
                Range::OutOfRange
            }
        })
        .collect()
}

/// The observation the core's range primitives read at `x` (heading 0, exact pose).
fn observe<'a>(scene: &Scene, x: Vec2, ring: &'a [Range], step: u32) -> Observation<'a> {
    let rel = scene.target - x;
    Observation {
        tick: step,
        ring,
        position: x,
        heading: 0.0,
        target: TargetReading {
            rel,
            range: rel.norm(),
            bearing: real::atan2(rel.y, rel.x),
        },
        ..Observation::empty()
    }
}

/// TangentBug (Kamon, Rivlin and Rimon) on the idealised robot, driven by the core's
/// own range primitives: the endpoints and the node choice ([`decide`]), the h tracker
/// ([`HTracker`], one step counting as one tick) and the boundary half ([`Boundary`]: the
/// leave test `d_reach < d_followed` and the loop test). Motion to goal moves in steps
/// of `ds` straight at T or at the chosen node's clearance point (`d_ref + 0.1` beside it,
/// so on the followed curve of a vertex), stopping exactly where a step enters a
/// followed region; there, or once h stops decreasing (then straight at T until the
/// curve), it follows the curve with the wall on the node's side.
///
/// ```
/// use bugnav_sim::idealised::{Obstacle, Outcome, Scene, tangentbug};
/// use bugnav_core::Vec2;
/// let scene = Scene { start: Vec2::new(-5.0, 0.0), target: Vec2::new(5.0, 0.0),
///     obstacles: vec![Obstacle::rectangle(Vec2::new(0.0, 0.3), [1.0, 2.0], 0.0, 0.4)] };
/// let run = tangentbug(&scene, 0.01);
/// assert_eq!(run.outcome, Outcome::Reached);
/// assert!(run.path_length < 10.0 + 2.0 * scene.obstacles[0].curve_length());
/// ```
pub fn tangentbug(scene: &Scene, ds: Real) -> Run {
    let mut run = new_run(scene);
    let mut x = scene.start;
    let d_ref = scene.obstacles.first().map_or(0.4, Obstacle::d_ref);
    let d_hit = d_ref + 0.1;
    let mut h = HTracker::new();
    let mut trapped = false;
    let mut side = Side::Left;
    let budget = 200_000u32;
    for step in 0..budget {
        if (scene.target - x).norm() <= ds {
            run.path_length += (scene.target - x).norm();
            run.outcome = Outcome::Reached;
            return run;
        }
        let aim = mtg_aim(scene, x, step, d_ref, &mut h, &mut trapped, &mut side);
        let rest = (aim - x).norm();
        let next = if rest <= ds {
            aim
        } else {
            x + (aim - x) * (ds / rest)
        };
        let hit = scene
            .obstacles
            .iter()
            .enumerate()
            .filter_map(|(i, o)| o.entry(x, next).map(|(f, s)| (f, i, s)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((f, k, mut s)) = hit else {
            run.path_length += (next - x).norm();
            x = next;
            continue;
        };
        let at = x + (next - x) * f;
        run.path_length += (at - x).norm();
        x = at;
        run.hits.push((k, x));
        if run.hits.len() > MAX_HITS {
            return run;
        }
        // Boundary following, wall on `side`: anticlockwise with the wall on the left.
        let o = &scene.obstacles[k];
        let sense = side.sign();
        let mut boundary = Boundary::start(x);
        let cap = 3.0 * o.curve_length() + 10.0;
        let mut along = 0.0;
        loop {
            let ring = ring_at(scene, x);
            match boundary.update(&observe(scene, x, &ring, step), d_hit) {
                BoundaryStep::Follow => {}
                BoundaryStep::Leave => {
                    // Leave only where motion to goal does not head straight back into
                    // this obstacle's followed region.
                    let (mut h2, mut trapped2, mut side2) = (HTracker::new(), false, side);
                    let aim = mtg_aim(scene, x, step, d_ref, &mut h2, &mut trapped2, &mut side2);
                    let next = x + (aim - x) * (ds / (aim - x).norm().max(ds));
                    if o.entry(x, next).is_none() {
                        run.leaves.push(x);
                        h = HTracker::new();
                        trapped = false;
                        break;
                    }
                }
                BoundaryStep::Looped => {
                    run.outcome = Outcome::Unreachable;
                    return run;
                }
            }
            if along > cap {
                return run; // StepLimit
            }
            let prev = x;
            s = o.advance(s, sense, ds);
            x = o.point_at(s);
            let moved = (x - prev).norm();
            along += moved;
            run.path_length += moved;
            run.followed[k] += moved;
        }
    }
    run
}
