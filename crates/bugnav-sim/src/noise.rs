//! Noise and failure models of a run (paper section 4; docs/as-run.md section 4), each
//! drawn from its own seeded stream so that adding one never shifts another.
//!
//! | model | as the authors coded it | unit |
//! |---|---|---|
//! | odometry drift, [`OdometryNoise::AsCoded`] | each tick the estimate moves by N(0.035 v, sigma) along the true heading | sigma: m per 0.1 s tick (the paper's "0.1 m/s" is 1.0 here; as-run 10.9) |
//! | odometry drift, [`OdometryNoise::Velocity`] | the physically stated variant: speed noise and heading-rate noise | m/s and rad/s |
//! | distance-to-target noise | the perceived range is N(range, sigma), a fresh draw each tick; the bearing stays exact | m |
//! | range-sensor noise and dropouts | not in the paper: N(0, sigma) on each in-range reading, and a probability that a ray reads out of range | m, probability per ray and reading |
//!
//! Hit-point recognition failures belong to the controllers that recognise hit points
//! (`bugnav_core::algorithms::common::RecognitionFailures`).
//!
//! ## The tick rate (docs/as-run.md section 4.1)
//!
//! The authors ran 10 control ticks a second and stated every level per tick. bugnav
//! keeps those levels as the inputs (so a study file means what the paper's levels
//! meant) and reads them as levels **per 0.1 s**, converting to the tick actually run,
//! so that a run at 20 Hz has the same drift per metre and the same failure rate per
//! second as at 10 Hz. At exactly 10 Hz every conversion is the identity, bit for bit
//! (the functions below return their input unchanged), so the as-run results do not move.
//!
//! | model | what it is | at a tick of dt seconds |
//! |---|---|---|
//! | odometry step 0.035 v | a speed: 0.35 m/s per unit | `0.035 (0.1 / dt) v` ([`step_per_tick`]) |
//! | as-coded odometry sigma | a random walk of the estimate | `sigma sqrt(dt / 0.1)` ([`random_walk_sigma`]): the same variance per metre and per second |
//! | velocity-model sigmas | white speed and heading-rate noise, stated as the sd of a 0.1 s average | per-tick sd `sigma sqrt(0.1 / dt)` ([`white_noise_sigma`]) |
//! | false positives | a rate in time: a draw every tick of a segment | `1 - (1 - p)^(dt / 0.1)` ([`rate_per_tick`]) |
//! | false negatives, per tick | a draw every tick while at a stored hit point | `p^(dt / 0.1)` ([`miss_per_tick`]) |
//! | false negatives, per segment | one draw per wall-following segment: an event | unchanged |
//! | distance-to-target, range noise, dropouts | a property of each reading | unchanged |
//!
//! Per-reading noise is not converted: a sensor reading has its error whatever the rate
//! it is read at. Its effect on a run does depend on the rate (more readings a second,
//! more chances of a low range reading below r_H), as it would on a real robot.

use bugnav_core::real::{from_f64, to_f64};
use bugnav_core::rng::{Pcg32, unit_f64};
use bugnav_core::{Range, Twist};

use crate::geometry::Vec2;
use crate::seeds::{Purpose, derive};

/// Odometry noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdometryNoise {
    /// The authors' model: the per-tick displacement estimate `0.035 v` gets Gaussian
    /// noise of `sigma_per_tick` metres, along the true heading, even when standing
    /// still. Levels as run: 0.05 to 0.20. At other tick rates than 10 Hz the level is
    /// that of a 0.1 s tick, and the per-tick sd is [`random_walk_sigma`] of it.
    AsCoded {
        /// Standard deviation of the displacement per 0.1 s tick, m (the as-run level;
        /// the per-tick value at the actual tick rate follows from it).
        sigma_per_tick: f64,
    },
    /// Speed noise and heading-rate noise, in physical units: the estimate moves by
    /// `(0.35 v + N(0, sigma_speed)) dt` along a heading estimate whose error grows by
    /// `N(0, sigma_heading_rate) dt` a tick at 10 Hz. Both are white noise stated as the
    /// sd of a 0.1 s average: at other rates the per-tick sd is [`white_noise_sigma`] of
    /// it, so that the drift per second does not depend on the rate. The controller still reads the true heading
    /// (as the authors' robots did); only the position estimate suffers.
    Velocity {
        /// Standard deviation of the speed, m/s.
        sigma_speed: f64,
        /// Standard deviation of the heading rate, rad/s.
        sigma_heading_rate: f64,
    },
}

impl Default for OdometryNoise {
    fn default() -> Self {
        OdometryNoise::AsCoded {
            sigma_per_tick: 0.0,
        }
    }
}

/// Every noise source of a run. [`Default`] is noise-free.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoiseModel {
    /// Odometry drift.
    pub odometry: OdometryNoise,
    /// Standard deviation of the perceived range to the target, m.
    pub distance_sigma: f64,
    /// Standard deviation of each in-range sensor reading, m.
    pub range_sigma: f64,
    /// Probability that a ray reads out of range, per ray and tick.
    pub range_dropout: f64,
}

/// The random streams of the noise sources of one run.
#[derive(Clone, Debug)]
pub struct NoiseStreams {
    model: NoiseModel,
    odometry: Normals,
    distance: Normals,
    ranges: Pcg32,
    heading_error: f64,
    /// The range noise's buffers, kept from tick to tick.
    batch: Batch,
}

/// The tick period the authors ran and stated their per-tick levels for, s.
pub const AS_RUN_TICK_PERIOD: f64 = 0.1;

/// The tick rate the authors ran, Hz.
pub const AS_RUN_TICK_RATE: f64 = 10.0;

/// The odometry step per tick, m per unit of v, at `tick_rate` Hz, from the as-run step
/// per 0.1 s tick: the same assumed speed (0.35 m/s per unit) at any rate. Exactly
/// `step_10hz` at 10 Hz.
///
/// ```
/// use bugnav_sim::noise::step_per_tick;
/// assert_eq!(step_per_tick(0.035, 10.0), 0.035);
/// assert!((step_per_tick(0.035, 20.0) - 0.0175).abs() < 1e-15);
/// ```
pub fn step_per_tick(step_10hz: f64, tick_rate: f64) -> f64 {
    if tick_rate == AS_RUN_TICK_RATE {
        step_10hz
    } else {
        step_10hz * (AS_RUN_TICK_RATE / tick_rate)
    }
}

/// The per-tick sd of a random walk whose sd per 0.1 s tick is `sigma_10hz`, at a tick
/// of `dt` s: `sigma sqrt(dt / 0.1)`, the same variance per second (and per metre, at a
/// given speed). Exactly `sigma_10hz` at `dt` = 0.1.
///
/// ```
/// use bugnav_sim::noise::random_walk_sigma;
/// assert_eq!(random_walk_sigma(0.1, 0.1), 0.1);
/// assert!((random_walk_sigma(0.1, 0.05) - 0.1 / 2f64.sqrt()).abs() < 1e-15);
/// ```
pub fn random_walk_sigma(sigma_10hz: f64, dt: f64) -> f64 {
    if dt == AS_RUN_TICK_PERIOD {
        sigma_10hz
    } else {
        sigma_10hz * (dt / AS_RUN_TICK_PERIOD).sqrt()
    }
}

/// The per-tick sd of white noise stated as the sd of a 0.1 s average, at a tick of `dt`
/// s: `sigma sqrt(0.1 / dt)`, so that its integral over a second has the same variance
/// at any rate. Exactly `sigma_10hz` at `dt` = 0.1.
pub fn white_noise_sigma(sigma_10hz: f64, dt: f64) -> f64 {
    if dt == AS_RUN_TICK_PERIOD {
        sigma_10hz
    } else {
        sigma_10hz * (AS_RUN_TICK_PERIOD / dt).sqrt()
    }
}

/// The per-tick probability of an event that happens with probability `p_10hz` per 0.1 s
/// tick, at a tick of `dt` s: `1 - (1 - p)^(dt / 0.1)`, the same rate per second (the
/// chance of no event in a second is the same). Exactly `p_10hz` at `dt` = 0.1 (where
/// the formula would not always round back to `p`).
///
/// ```
/// use bugnav_sim::noise::rate_per_tick;
/// assert_eq!(rate_per_tick(0.0025, 0.1), 0.0025);
/// let p20 = rate_per_tick(0.0025, 0.05);
/// assert!(((1.0 - p20) * (1.0 - p20) - (1.0 - 0.0025)).abs() < 1e-15);
/// assert_eq!(rate_per_tick(0.0, 0.05), 0.0);
/// assert_eq!(rate_per_tick(1.0, 0.05), 1.0);
/// ```
pub fn rate_per_tick(p_10hz: f64, dt: f64) -> f64 {
    if dt == AS_RUN_TICK_PERIOD {
        p_10hz
    } else {
        1.0 - libm::pow(1.0 - p_10hz, dt / AS_RUN_TICK_PERIOD)
    }
}

/// The per-tick probability of a miss that has probability `p_10hz` per 0.1 s tick, at
/// a tick of `dt` s: `p^(dt / 0.1)`, so that the chance of missing for a whole second is
/// the same at any rate. Exactly `p_10hz` at `dt` = 0.1.
pub fn miss_per_tick(p_10hz: f64, dt: f64) -> f64 {
    if dt == AS_RUN_TICK_PERIOD {
        p_10hz
    } else {
        libm::pow(p_10hz, dt / AS_RUN_TICK_PERIOD)
    }
}

/// Per-source stream keys (part of the meaning of recorded seeds: never renumber).
const ODOMETRY: u64 = 1;
const DISTANCE: u64 = 2;
const RANGES: u64 = 3;

impl NoiseStreams {
    /// The streams of a run seeded by `seed`.
    pub fn new(model: NoiseModel, seed: u64) -> Self {
        let stream = |k| Pcg32::new(derive(seed, Purpose::Noise, &[k]));
        NoiseStreams {
            model,
            odometry: Normals::new(stream(ODOMETRY)),
            distance: Normals::new(stream(DISTANCE)),
            ranges: stream(RANGES),
            heading_error: 0.0,
            batch: Batch::default(),
        }
    }

    /// The model.
    pub fn model(&self) -> &NoiseModel {
        &self.model
    }

    /// The estimate's displacement this tick, from the previous command and the true
    /// heading. `step_per_unit` is the odometry step of this tick per unit (the as-coded
    /// 0.035 m at 10 Hz, [`step_per_tick`] of it otherwise); `dt` the tick, s, which
    /// converts the noise levels (module docs, "The tick rate").
    pub fn odometry_step(
        &mut self,
        previous: Twist,
        heading: f64,
        step_per_unit: f64,
        dt: f64,
    ) -> Vec2 {
        match self.model.odometry {
            OdometryNoise::AsCoded { sigma_per_tick } => {
                let mut step = step_per_unit * to_f64(previous.v);
                if sigma_per_tick > 0.0 {
                    step += random_walk_sigma(sigma_per_tick, dt) * self.odometry.next();
                }
                Vec2::from_angle(heading) * step
            }
            OdometryNoise::Velocity {
                sigma_speed,
                sigma_heading_rate,
            } => {
                let assumed_speed = step_per_unit / dt; // 0.35 m/s per unit
                let mut speed = assumed_speed * to_f64(previous.v);
                if sigma_speed > 0.0 {
                    speed += white_noise_sigma(sigma_speed, dt) * self.odometry.next();
                }
                if sigma_heading_rate > 0.0 {
                    self.heading_error +=
                        white_noise_sigma(sigma_heading_rate, dt) * dt * self.odometry.next();
                }
                Vec2::from_angle(heading + self.heading_error) * (speed * dt)
            }
        }
    }

    /// This tick's distance-to-target error, m (0 without that noise): one draw, so that
    /// the estimated range and the beacon's range of a tick carry the same error. The
    /// perceived range is `range + distance_error()`.
    pub fn distance_error(&mut self) -> f64 {
        if self.model.distance_sigma > 0.0 {
            self.model.distance_sigma * self.distance.next()
        } else {
            0.0
        }
    }

    /// Applies range noise and dropouts to `rays` in order (a scan's, in place, or the
    /// omnidirectional ring's readings); `max_range`: beyond it, out of range.
    #[inline]
    pub fn apply_to_ranges(&mut self, rays: &mut [Range], max_range: f64) {
        // Most runs have no range noise: only this test is inlined into the tick.
        if self.model.range_sigma <= 0.0 && self.model.range_dropout <= 0.0 {
            return;
        }
        self.apply_range_noise(rays, max_range);
    }

    /// [`NoiseStreams::apply_to_ranges`] where there is range noise.
    #[inline(never)]
    fn apply_range_noise(&mut self, rays: &mut [Range], max_range: f64) {
        let (sigma, dropout) = (self.model.range_sigma, self.model.range_dropout);
        // Ray by ray, in order: a dropout's draw (if any), then, for a reading kept, its
        // normal's two draws. The draws are made in that order and the normals taken
        // afterwards, side by side ([`normals`]); with one kind of noise alone (as a
        // study's noise axes have it), how many words the draws take is known first, and
        // the stream's words are made in bulk ([`words`]). The same numbers from the same
        // stream. (The buffers are the streams' own, kept from tick to tick.)
        let NoiseStreams { ranges, batch, .. } = self;
        let Batch { u1, u2, at, w, z } = batch;
        if sigma <= 0.0 {
            let w = grown(w, 2 * rays.len());
            words(ranges, w);
            for (r, w) in rays.iter_mut().zip(w.chunks_exact(2)) {
                if unit_f64(w[0], w[1]) < dropout {
                    *r = Range::OutOfRange;
                }
            }
            return;
        }
        u1.clear();
        u2.clear();
        at.clear();
        if dropout > 0.0 {
            for (j, r) in rays.iter_mut().enumerate() {
                if ranges.next_f64() < dropout {
                    *r = Range::OutOfRange;
                } else if let Range::Hit(_) = *r {
                    let (a, b) = ranges.next_normal_draws();
                    u1.push(a);
                    u2.push(b);
                    at.push(j);
                }
            }
        } else {
            at.extend((0..rays.len()).filter(|&j| matches!(rays[j], Range::Hit(_))));
            let w = grown(w, 4 * at.len());
            words(ranges, w);
            for w in w.chunks_exact(4) {
                u1.push(1.0 - unit_f64(w[0], w[1]));
                u2.push(unit_f64(w[2], w[3]));
            }
        }
        let z = grown(z, at.len());
        normals(u1, u2, z);
        for (&j, &z) in at.iter().zip(z.iter()) {
            if let Range::Hit(d) = rays[j] {
                let noisy = (to_f64(d) + sigma * z).max(0.0);
                rays[j] = if noisy <= max_range {
                    Range::Hit(from_f64(noisy))
                } else {
                    Range::OutOfRange
                };
            }
        }
    }
}

/// A stream that gives only normals (the odometry's, the distance's): made eight at a
/// time ([`normals`]), and handed out one by one in the order [`Pcg32::next_normal`]
/// would give them. Nothing else reads the stream, so drawing ahead changes no value.
#[derive(Clone, Debug)]
struct Normals {
    rng: Pcg32,
    ahead: [f64; 8],
    /// How many of `ahead` are handed out already.
    used: usize,
}

impl Normals {
    fn new(rng: Pcg32) -> Self {
        Normals {
            rng,
            ahead: [0.0; 8],
            used: 8,
        }
    }

    /// The stream's next normal.
    fn next(&mut self) -> f64 {
        if self.used == self.ahead.len() {
            let (mut u1, mut u2) = ([0.0; 8], [0.0; 8]);
            for k in 0..8 {
                (u1[k], u2[k]) = self.rng.next_normal_draws();
            }
            normals(&u1, &u2, &mut self.ahead);
            self.used = 0;
        }
        self.used += 1;
        self.ahead[self.used - 1]
    }
}

/// The range noise's buffers ([`NoiseStreams::apply_to_ranges`]): a tick's draws (`u1`,
/// `u2`), the rays they are for (`at`), the stream's words (`w`) and the normals (`z`).
#[derive(Clone, Debug, Default)]
struct Batch {
    u1: Vec<f64>,
    u2: Vec<f64>,
    at: Vec<usize>,
    w: Vec<u32>,
    z: Vec<f64>,
}

/// The first `len` elements of `v`, grown (with zeros) if it is shorter: a buffer reused
/// from tick to tick is written once, when it first grows, not zeroed each tick.
fn grown<T: Copy + Default>(v: &mut Vec<T>, len: usize) -> &mut [T] {
    if v.len() < len {
        v.resize(len, T::default());
    }
    &mut v[..len]
}

/// The stream's next words into `out`, eight at a time with AVX2 on a CPU that has it
/// ([`Pcg32::fill_u32_avx2`], the same words) unless `BUGNAV_SIMD=portable` asks for the
/// portable code.
fn words(rng: &mut Pcg32, out: &mut [u32]) {
    #[cfg(target_arch = "x86_64")]
    if out.len() >= 8 && has_avx2() {
        // SAFETY: the CPU has AVX2 (just checked).
        return unsafe { rng.fill_u32_avx2(out) };
    }
    rng.fill_u32(out);
}

/// Whether the batched noise may use AVX2: the CPU has it and `BUGNAV_SIMD=portable`
/// does not ask for the portable code ([`crate::batch::Kernel::detect`]).
#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    !crate::batch::Kernel::detect().is_portable() && std::arch::is_x86_feature_detected!("avx2")
}

/// [`bugnav_core::rng::normal_of`] of each pair of draws: four at a time with AVX2
/// ([`bugnav_core::rng::normals_avx2`], the same bits) on a CPU that has it, unless
/// `BUGNAV_SIMD=portable` asks for the portable code ([`crate::batch::Kernel::detect`]).
fn normals(u1: &[f64], u2: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 (just checked).
        return unsafe { bugnav_core::rng::normals_avx2(u1, u2, out) };
    }
    for ((z, &a), &b) in out.iter_mut().zip(u1).zip(u2) {
        *z = bugnav_core::rng::normal_of(a, b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean_sd(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        (
            m,
            (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n).sqrt(),
        )
    }

    #[test]
    fn as_coded_odometry_step_is_normal_around_0_035_v_along_the_heading() {
        let model = NoiseModel {
            odometry: OdometryNoise::AsCoded {
                sigma_per_tick: 0.1,
            },
            ..Default::default()
        };
        let mut s = NoiseStreams::new(model, 1);
        let steps: Vec<f64> = (0..100_000)
            .map(|_| s.odometry_step(Twist::new(1.0, 0.0), 0.0, 0.035, 0.1).x)
            .collect();
        let (m, sd) = mean_sd(&steps);
        assert!((m - 0.035).abs() < 0.002, "mean {m}");
        assert!((sd - 0.1).abs() < 0.002, "sd {sd}");
        // Along the heading only, and even when standing still.
        let v = s.odometry_step(Twist::STOP, std::f64::consts::FRAC_PI_2, 0.035, 0.1);
        assert!(v.x.abs() < 1e-12 && v.y != 0.0);
    }

    #[test]
    fn velocity_odometry_noise_has_its_stated_units() {
        let model = NoiseModel {
            odometry: OdometryNoise::Velocity {
                sigma_speed: 0.2,
                sigma_heading_rate: 0.0,
            },
            ..Default::default()
        };
        let mut s = NoiseStreams::new(model, 2);
        // Speed noise of 0.2 m/s over 0.1 s ticks: displacement sd 0.02 m, mean 0.035 m.
        let steps: Vec<f64> = (0..100_000)
            .map(|_| s.odometry_step(Twist::new(1.0, 0.0), 0.0, 0.035, 0.1).x)
            .collect();
        let (m, sd) = mean_sd(&steps);
        assert!(
            (m - 0.035).abs() < 0.001 && (sd - 0.02).abs() < 0.0005,
            "mean {m} sd {sd}"
        );
        // Heading-rate noise of 0.5 rad/s: after 100 ticks (10 s) the heading error has sd 0.5 sqrt(10 s) * sqrt(0.1 s).
        let model = NoiseModel {
            odometry: OdometryNoise::Velocity {
                sigma_speed: 0.0,
                sigma_heading_rate: 0.5,
            },
            ..Default::default()
        };
        let errors: Vec<f64> = (0..4000)
            .map(|k| {
                let mut s = NoiseStreams::new(model, 100 + k);
                for _ in 0..100 {
                    s.odometry_step(Twist::new(1.0, 0.0), 0.0, 0.035, 0.1);
                }
                s.heading_error
            })
            .collect();
        let (m, sd) = mean_sd(&errors);
        let expected = 0.5 * 0.1 * 10.0; // sigma * dt * sqrt(100)
        // Standard errors over 4 000 runs: 0.008 for the mean, 0.006 for the sd.
        assert!(
            m.abs() < 0.03 && (sd - expected).abs() < 0.025,
            "mean {m} sd {sd} expected {expected}"
        );
    }

    #[test]
    fn distance_noise_is_a_fresh_normal_draw_each_tick() {
        let model = NoiseModel {
            distance_sigma: 2.0,
            ..Default::default()
        };
        let mut s = NoiseStreams::new(model, 3);
        let xs: Vec<f64> = (0..100_000).map(|_| 5.0 + s.distance_error()).collect();
        let (m, sd) = mean_sd(&xs);
        assert!(
            (m - 5.0).abs() < 0.03 && (sd - 2.0).abs() < 0.03,
            "mean {m} sd {sd}"
        );
        let lag1 = xs
            .windows(2)
            .map(|w| (w[0] - 5.0) * (w[1] - 5.0))
            .sum::<f64>()
            / (xs.len() as f64 * 4.0);
        assert!(lag1.abs() < 0.02, "draws are correlated: {lag1}");
    }

    #[test]
    fn range_noise_and_dropouts() {
        let model = NoiseModel {
            range_sigma: 0.05,
            range_dropout: 0.1,
            ..Default::default()
        };
        let mut s = NoiseStreams::new(model, 4);
        let (mut dropped, mut values) = (0, Vec::new());
        for _ in 0..10_000 {
            let mut rays = [Range::Hit(1.0); 24];
            s.apply_to_ranges(&mut rays, 2.0);
            for r in rays {
                match r {
                    Range::OutOfRange => dropped += 1,
                    Range::Hit(d) => values.push(d),
                }
            }
        }
        let share = dropped as f64 / 240_000.0;
        assert!((share - 0.1).abs() < 0.003, "dropout share {share}");
        let (m, sd) = mean_sd(&values);
        assert!(
            (m - 1.0).abs() < 0.001 && (sd - 0.05).abs() < 0.001,
            "mean {m} sd {sd}"
        );
        // Noise-free streams leave the scan untouched.
        let mut quiet = NoiseStreams::new(NoiseModel::default(), 4);
        let clean = [Range::Hit(1.0); 24];
        let mut rays = clean;
        quiet.apply_to_ranges(&mut rays, 2.0);
        assert_eq!(rays, clean);
    }

    /// [`NoiseStreams::apply_to_ranges`] as it was written before its normals were
    /// batched: ray by ray, each normal drawn and transformed in turn.
    fn ray_by_ray(s: &mut NoiseStreams, rays: &mut [Range], max_range: f64) {
        let (sigma, dropout) = (s.model.range_sigma, s.model.range_dropout);
        for r in rays.iter_mut() {
            if dropout > 0.0 && s.ranges.next_f64() < dropout {
                *r = Range::OutOfRange;
            } else if let (Range::Hit(d), true) = (*r, sigma > 0.0) {
                let noisy = (to_f64(d) + sigma * s.ranges.next_normal()).max(0.0);
                *r = if noisy <= max_range {
                    Range::Hit(from_f64(noisy))
                } else {
                    Range::OutOfRange
                };
            }
        }
    }

    #[test]
    fn the_batched_range_noise_is_the_ray_by_ray_one() {
        let mut rng = Pcg32::new(0x7261_6e67);
        for case in 0..3_000u32 {
            let model = NoiseModel {
                range_sigma: [0.0, 0.01, 0.05, 1.0][case as usize % 4],
                range_dropout: [0.0, 0.1, 0.5][case as usize / 4 % 3],
                ..Default::default()
            };
            // Wedges, rings, a ring larger than the survey's, one ray and none.
            let n = [24, 120, 300, 1, 0][case as usize % 5];
            let rays: Vec<Range> = (0..n)
                .map(|_| match rng.below(3) {
                    0 => Range::OutOfRange,
                    _ => Range::Hit(from_f64(rng.next_f64() * 2.0)),
                })
                .collect();
            let (mut a, mut b) = (
                NoiseStreams::new(model, u64::from(case)),
                NoiseStreams::new(model, u64::from(case)),
            );
            let (mut got, mut want) = (rays.clone(), rays);
            for _ in 0..3 {
                a.apply_to_ranges(&mut got, 2.0);
                ray_by_ray(&mut b, &mut want, 2.0);
                assert_eq!(got, want, "case {case}");
            }
            assert_eq!(
                a.ranges, b.ranges,
                "the stream ends where it did, case {case}"
            );
        }
    }

    #[test]
    fn a_normals_stream_gives_next_normal_after_next_normal() {
        for seed in 0..50u64 {
            let mut ahead = Normals::new(Pcg32::new(seed));
            let mut one_by_one = Pcg32::new(seed);
            for _ in 0..(seed as usize * 7 % 40 + 1) {
                assert_eq!(
                    ahead.next().to_bits(),
                    one_by_one.next_normal().to_bits(),
                    "seed {seed}"
                );
            }
        }
    }
}
