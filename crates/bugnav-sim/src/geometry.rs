//! Shapes and the exact geometric queries on them: ray casts, distances, and the swept
//! disc test used for collisions. Plain data and free functions, in the spirit of parry.

/// The simulator's vector: always `f64`, whatever the controllers compute in
/// (`bugnav_core::real`); converted at the controller's boundary.
pub use bugnav_core::geometry::double::Vec2;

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
        norm(p - self.closest_point(p))
    }
}

/// [`Vec2::norm`] by the standard library's square root: the same bits (IEEE square
/// roots are correctly rounded), but in the scans compiled for AVX it is AVX's
/// instruction. `libm`'s is SSE2 assembly, and an SSE2 instruction among AVX ones
/// stalls: in the ring scan's AVX build it made a scan 4.3 us against 1.9
/// (`bench/avx_mixing.py` refuses such a build).
#[inline]
pub fn norm(v: Vec2) -> f64 {
    v.norm2().sqrt()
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

/// A run of rays as lanes (a structure of arrays): origins `(ox, oy)` and unit
/// directions `(dx, dy)`, one element per ray, all of one length.
#[derive(Clone, Copy, Debug)]
pub struct RayLanes<'a> {
    /// Origins' x.
    pub ox: &'a [f64],
    /// Origins' y.
    pub oy: &'a [f64],
    /// Directions' x.
    pub dx: &'a [f64],
    /// Directions' y.
    pub dy: &'a [f64],
}

impl RayLanes<'_> {
    /// Number of rays.
    pub fn len(&self) -> usize {
        self.ox.len()
    }

    /// True if there are no rays.
    pub fn is_empty(&self) -> bool {
        self.ox.is_empty()
    }

    /// Ray `j` of the run.
    pub fn ray(&self, j: usize) -> Ray {
        Ray {
            origin: Vec2::new(self.ox[j], self.oy[j]),
            dir: Vec2::new(self.dx[j], self.dy[j]),
        }
    }
}

/// [`ray_segment`] for every ray of `rays`, keeping each ray's nearest hit in `best`
/// (`best[j]` becomes `t` where that is strictly less). The arithmetic is `ray_segment`'s, operation for
/// operation, with the misses masked rather than branched on: the same bits, and a
/// loop the compiler turns into SIMD over rays (a ring scan casts a run of consecutive
/// rays against each wall).
///
/// ```
/// use bugnav_sim::geometry::*;
/// let seg = Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0));
/// let lanes = RayLanes { ox: &[0.0, 0.0], oy: &[0.0, 0.0], dx: &[1.0, 0.0], dy: &[0.0, 1.0] };
/// let mut best = [f64::INFINITY; 2];
/// ray_segment_lanes(lanes, &seg, &mut best);
/// assert_eq!(best, [1.0, f64::INFINITY]);
/// ```
#[inline]
pub fn ray_segment_lanes(rays: RayLanes<'_>, seg: &Segment, best: &mut [f64]) {
    let e = seg.b - seg.a;
    let n = best.len();
    let (ox, oy, dx, dy) = (&rays.ox[..n], &rays.oy[..n], &rays.dx[..n], &rays.dy[..n]);
    for j in 0..n {
        let denom = dx[j] * e.y - dy[j] * e.x;
        let (aox, aoy) = (seg.a.x - ox[j], seg.a.y - oy[j]);
        let t = (aox * e.y - aoy * e.x) / denom;
        let u = (aox * dy[j] - aoy * dx[j]) / denom;
        // `ray_segment`'s test written out: `RangeInclusive::contains` here compiles to
        // 7 % more instructions per ring scan (bench/ring_instructions.sh).
        #[allow(clippy::manual_range_contains)]
        let hit = denom != 0.0 && t >= 0.0 && u >= 0.0 && u <= 1.0;
        // Kept only where strictly nearer (what `min` does on x86-64, written out so
        // that every target and kernel agrees on a tie of +0 and -0).
        best[j] = if hit && t < best[j] { t } else { best[j] };
    }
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
    // Written so that a ray of NaNs (a heading of infinity) misses, as it misses walls.
    if disc.is_nan() || disc < 0.0 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use bugnav_core::rng::Pcg32;

    /// The batched cast gives `ray_segment`'s bits on every ray, including rays parallel
    /// to the wall, rays through its ends and rays starting on it.
    #[test]
    fn lanes_equal_the_scalar_cast() {
        let mut rng = Pcg32::new(11);
        let coord = |rng: &mut Pcg32| rng.next_f64() * 8.0 - 4.0;
        for case in 0..2000 {
            let a = Vec2::new(coord(&mut rng), coord(&mut rng));
            // Every other wall axis-aligned, as in the paper's maps, so that ray 4 (along
            // the x axis) is exactly parallel to some.
            let b = match case % 2 {
                0 => Vec2::new(coord(&mut rng), a.y),
                _ => Vec2::new(coord(&mut rng), coord(&mut rng)),
            };
            let seg = Segment::new(a, b);
            let rays: Vec<Ray> = (0..9)
                .map(|k| {
                    let origin = match k {
                        0 => seg.a,
                        1 => (seg.a + seg.b) * 0.5,
                        _ => Vec2::new(coord(&mut rng), coord(&mut rng)),
                    };
                    let dir = match k {
                        2 => (seg.b - seg.a) * (1.0 / (seg.b - seg.a).norm()),
                        3 => {
                            let to = seg.b - origin;
                            to * (1.0 / to.norm())
                        }
                        4 => Vec2::new(1.0, 0.0),
                        _ => Vec2::from_angle(rng.next_f64() * std::f64::consts::TAU),
                    };
                    Ray { origin, dir }
                })
                .collect();
            let lane = |f: fn(&Ray) -> f64| rays.iter().map(f).collect::<Vec<f64>>();
            let (ox, oy) = (lane(|r| r.origin.x), lane(|r| r.origin.y));
            let (dx, dy) = (lane(|r| r.dir.x), lane(|r| r.dir.y));
            let start: Vec<f64> = (0..rays.len())
                .map(|k| [f64::INFINITY, 1.0, 0.5][k % 3])
                .collect();
            let mut best = start.clone();
            let lanes = RayLanes {
                ox: &ox,
                oy: &oy,
                dx: &dx,
                dy: &dy,
            };
            ray_segment_lanes(lanes, &seg, &mut best);
            for (k, ray) in rays.iter().enumerate() {
                let want = ray_segment(ray, &seg).map_or(start[k], |t| start[k].min(t));
                assert_eq!(best[k].to_bits(), want.to_bits(), "case {case}, ray {k}");
            }
        }
    }
}
