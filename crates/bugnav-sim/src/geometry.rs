//! Shapes and the exact geometric queries on them: ray casts, distances, and the swept
//! disc test used for collisions. Plain data and free functions, in the spirit of parry.

pub use bugnav_core::Vec2;

/// A wall segment from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// First end point.
    pub a: Vec2,
    /// Second end point.
    pub b: Vec2,
}

/// A disc obstacle (the target "tower" robot).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre.
    pub center: Vec2,
    /// Radius, m.
    pub radius: f64,
}

/// A ray: origin and unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec2,
    /// Unit direction.
    pub dir: Vec2,
}

impl Segment {
    /// A segment between two points.
    pub const fn new(a: Vec2, b: Vec2) -> Self {
        Segment { a, b }
    }
    /// Closest point of the segment to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let e = self.b - self.a;
        let l2 = e.norm2();
        if l2 == 0.0 {
            return self.a;
        }
        let u = ((p - self.a).dot(e) / l2).clamp(0.0, 1.0);
        self.a + e * u
    }
    /// Euclidean distance from `p` to the segment.
    pub fn distance(&self, p: Vec2) -> f64 {
        (p - self.closest_point(p)).norm()
    }
}

/// Distance along `ray` to `seg`, if the ray hits it (t >= 0). A ray parallel to the
/// segment never hits it: walls are closed shapes, so another edge is hit instead.
///
/// ```
/// use bugnav_sim::geometry::*;
/// let seg = Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0));
/// let ray = Ray { origin: Vec2::ZERO, dir: Vec2::new(1.0, 0.0) };
/// assert_eq!(ray_segment(&ray, &seg), Some(1.0));
/// ```
pub fn ray_segment(ray: &Ray, seg: &Segment) -> Option<f64> {
    let e = seg.b - seg.a;
    let denom = ray.dir.cross(e);
    if denom == 0.0 {
        return None;
    }
    let ao = seg.a - ray.origin;
    let t = ao.cross(e) / denom;
    let u = ao.cross(ray.dir) / denom;
    (t >= 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
}

/// Distance along `ray` to the circle's boundary, if hit from outside (t >= 0).
pub fn ray_circle(ray: &Ray, c: &Circle) -> Option<f64> {
    let m = ray.origin - c.center;
    let b = m.dot(ray.dir);
    let cc = m.norm2() - c.radius * c.radius;
    if cc > 0.0 && b > 0.0 {
        return None;
    }
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    Some((-b - disc.sqrt()).max(0.0))
}

/// Earliest fraction `t` in [0, 1] of the motion `p0 -> p0 + delta` at which a disc of
/// radius `r` centred on the moving point touches `seg`, with the contact normal
/// (pointing from the wall to the disc). A disc already touching and moving inwards
/// gets `t = 0`; one moving away is not blocked.
pub fn sweep_disc_segment(p0: Vec2, delta: Vec2, r: f64, seg: &Segment) -> Option<(f64, Vec2)> {
    let closest = seg.closest_point(p0);
    let off = p0 - closest;
    let d = off.norm();
    if d <= r {
        let n = if d > 0.0 {
            off * (1.0 / d)
        } else {
            -delta * (1.0 / delta.norm())
        };
        return (delta.dot(n) < 0.0).then_some((0.0, n));
    }
    let mut best: Option<(f64, Vec2)> = None;
    let mut consider = |t: f64, n: Vec2| {
        if (0.0..=1.0).contains(&t) && best.is_none_or(|(bt, _)| t < bt) {
            best = Some((t, n));
        }
    };
    // The flat side of the capsule facing p0.
    let e = seg.b - seg.a;
    let len = e.norm();
    if len > 0.0 {
        let mut n = e.perp() * (1.0 / len);
        if (p0 - seg.a).dot(n) < 0.0 {
            n = -n;
        }
        let denom = delta.dot(n);
        if denom < 0.0 {
            // Plane: (p - a) . n = r
            let t = (r - (p0 - seg.a).dot(n)) / denom;
            let hit = p0 + delta * t;
            let u = (hit - seg.a).dot(e) / (len * len);
            if (0.0..=1.0).contains(&u) {
                consider(t, n);
            }
        }
    }
    // The rounded ends.
    for end in [seg.a, seg.b] {
        if let Some(t) = sweep_point_circle(p0, delta, end, r) {
            let hit = p0 + delta * t;
            let n = hit - end;
            let nl = n.norm();
            if nl > 0.0 {
                consider(t, n * (1.0 / nl));
            }
        }
    }
    best
}

/// Earliest `t` in [0, 1] at which `p0 + t delta` is within `r` of `c` (entering).
fn sweep_point_circle(p0: Vec2, delta: Vec2, c: Vec2, r: f64) -> Option<f64> {
    let a = delta.norm2();
    if a == 0.0 {
        return None;
    }
    let m = p0 - c;
    let b = m.dot(delta);
    let cc = m.norm2() - r * r;
    if b >= 0.0 {
        return None;
    }
    let disc = b * b - a * cc;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    (0.0..=1.0).contains(&t).then_some(t.max(0.0))
}

/// As [`sweep_disc_segment`], for a disc against a disc obstacle.
pub fn sweep_disc_circle(p0: Vec2, delta: Vec2, r: f64, c: &Circle) -> Option<(f64, Vec2)> {
    let rr = r + c.radius;
    let off = p0 - c.center;
    let d = off.norm();
    if d <= rr {
        let n = if d > 0.0 {
            off * (1.0 / d)
        } else {
            -delta * (1.0 / delta.norm())
        };
        return (delta.dot(n) < 0.0).then_some((0.0, n));
    }
    let t = sweep_point_circle(p0, delta, c.center, rr)?;
    let n = (p0 + delta * t) - c.center;
    Some((t, n * (1.0 / n.norm())))
}
