//! The robot: a disc with differential drive, as the authors ran the ARGoS FootBot
//! (docs/as-run.md section 1.1), moved kinematically and blocked by walls (section 1.4).

use bugnav_core::Twist;
use bugnav_core::geometry::double::wrap_angle;
use bugnav_core::real::to_f64;

use crate::geometry::{Vec2, sweep_disc_circle, sweep_disc_segment};
use crate::map::FOOTBOT_RADIUS;
use crate::trig::TrigMemo;
use crate::world::{QueryScratch, World};

/// FootBot wheel radius, m.
pub const WHEEL_RADIUS: f64 = 0.029112741;
/// One twist unit in m/s (and rad/s): ARGoS takes the wheel command
/// `(v -/+ 0.07 w) / 0.029112741` in cm/s, so the body moves at `0.01 / 0.029112741`
/// = 0.34349 m/s per unit of `v` and turns at the same number of rad/s per unit of `w`.
pub const TWIST_UNIT: f64 = 0.01 / WHEEL_RADIUS;

/// The collision skin: motion stops this far short of touching, m. It keeps rounding
/// from ever letting the disc overlap a wall.
pub const SKIN: f64 = 1e-6;

/// The robot's physical constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotParams {
    /// Body radius, m.
    pub radius: f64,
    /// m/s per twist unit of forward speed (and rad/s per unit of turn rate).
    pub twist_unit: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        RobotParams {
            radius: FOOTBOT_RADIUS,
            twist_unit: TWIST_UNIT,
        }
    }
}

/// Position and heading.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Centre, m.
    pub position: Vec2,
    /// Heading, rad, in (-pi, pi].
    pub heading: f64,
}

/// What one tick of motion did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// The new pose.
    pub pose: Pose,
    /// True if a wall (or the target) blocked part of the commanded motion.
    pub blocked: bool,
    /// Distance the centre actually moved, m.
    pub moved: f64,
}

/// The displacement of an exact unicycle arc: speed `v` (m/s), turn rate `w` (rad/s),
/// for `dt` seconds from heading `psi`.
///
/// ```
/// use bugnav_sim::robot::arc_displacement;
/// let d = arc_displacement(0.0, 1.0, 0.0, 2.0); // straight ahead
/// assert!((d.x - 2.0).abs() < 1e-12 && d.y.abs() < 1e-12);
/// ```
pub fn arc_displacement(psi: f64, v: f64, w: f64, dt: f64) -> Vec2 {
    arc_displacement_with(psi, v, w, dt, &mut TrigMemo::default())
}

/// [`arc_displacement`], its sines and cosines through `trig` (the same bits).
fn arc_displacement_with(psi: f64, v: f64, w: f64, dt: f64, trig: &mut TrigMemo) -> Vec2 {
    if (w * dt).abs() < 1e-9 {
        // Second-order expansion, exact to rounding for tiny turns.
        let mid = psi + 0.5 * w * dt;
        return Vec2::from_angle(mid) * (v * dt);
    }
    let r = v / w;
    let psi1 = psi + w * dt;
    // `sincos` gives `sin`'s and `cos`'s bits from one argument reduction; `psi` is
    // usually this tick's heading, whose the scan took, and `psi1` the next tick's.
    let ((s0, c0), (s1, c1)) = (trig.sincos(psi), trig.sincos(psi1));
    Vec2::new(r * (s1 - s0), r * (c0 - c1))
}

impl RobotParams {
    /// Moves the robot for one tick of `dt` seconds under command `cmd`.
    ///
    /// Rotation is always free (the body is a disc). Translation follows the arc; where
    /// it would enter a wall the disc stops at contact and slides along the wall with
    /// what is left of the motion (its tangential part), up to three contacts a tick.
    /// A final exact check guarantees the disc never overlaps a wall: a candidate pose
    /// that would is rejected and the robot stays put.
    pub fn step(
        &self,
        world: &World,
        pose: Pose,
        cmd: Twist,
        dt: f64,
        scratch: &mut QueryScratch,
    ) -> Motion {
        let v = to_f64(cmd.v) * self.twist_unit;
        let w = to_f64(cmd.w) * self.twist_unit;
        let heading = wrap_angle(pose.heading + w * dt);
        let mut delta = arc_displacement_with(pose.heading, v, w, dt, &mut scratch.trig);
        let start = pose.position;
        let mut p = start;
        let mut blocked = false;
        let r = self.radius + SKIN;
        if delta.norm2() > 0.0 {
            world.query_near(p, delta.norm() + r + 1e-3, scratch);
            for _ in 0..3 {
                let mut hit: Option<(f64, Vec2)> = None;
                // A wall farther than the motion plus the body cannot be touched: skipped
                // by a squared distance (no division or root), with room for rounding.
                let far = (delta.norm() + r) * (1.0 + 1e-9) + 1e-9;
                // (Only a finite distance is trusted: from a position of infinities the
                // squared distance can come out infinite where the exact test gives NaN.)
                let cull = far.is_finite() && p.x.is_finite() && p.y.is_finite();
                for &i in &scratch.candidates {
                    if cull && world.distance2(i as usize, p) > far * far {
                        continue;
                    }
                    if let Some(h) = sweep_disc_segment(p, delta, r, &world.segments()[i as usize])
                        && hit.is_none_or(|b| h.0 < b.0)
                    {
                        hit = Some(h);
                    }
                }
                for c in world.circles() {
                    if let Some(h) = sweep_disc_circle(p, delta, r, c)
                        && hit.is_none_or(|b| h.0 < b.0)
                    {
                        hit = Some(h);
                    }
                }
                match hit {
                    None => {
                        p = p + delta;
                        break;
                    }
                    Some((t, n)) => {
                        blocked = true;
                        p = p + delta * t;
                        let mut rest = delta * (1.0 - t);
                        let into = rest.dot(n);
                        if into < 0.0 {
                            rest = rest - n * into;
                        }
                        delta = rest;
                        if delta.norm2() < 1e-24 {
                            break;
                        }
                    }
                }
            }
            // The guarantee: never accept an overlapping pose.
            let clear = self.radius * (1.0 + 1e-9) + 1e-9;
            let cull = p.x.is_finite() && p.y.is_finite();
            let ok = scratch.candidates.iter().all(|&i| {
                (cull && world.distance2(i as usize, p) > clear * clear)
                    || world.segments()[i as usize].distance(p) >= self.radius
            }) && world
                .circles()
                .iter()
                .all(|c| (p - c.center).norm() >= self.radius + c.radius);
            if !ok {
                p = start;
                blocked = true;
            }
        }
        Motion {
            pose: Pose {
                position: p,
                heading,
            },
            blocked,
            moved: (p - start).norm(),
        }
    }
}
