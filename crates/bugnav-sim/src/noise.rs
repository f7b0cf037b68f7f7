//! Noise and failure models of a run (paper section 4; docs/as-run.md section 4), each
//! drawn from its own seeded stream so that adding one never shifts another.
//!
//! | model | as the authors coded it | unit |
//! |---|---|---|
//! | odometry drift, [`OdometryNoise::AsCoded`] | each tick the estimate moves by N(0.035 v, sigma) along the true heading | sigma: m per tick (the paper's "0.1 m/s" is 1.0 here; as-run 10.9) |
//! | odometry drift, [`OdometryNoise::Velocity`] | the physically stated variant: speed noise and heading-rate noise | m/s and rad/s |
//! | distance-to-target noise | the perceived range is N(range, sigma), a fresh draw each tick; the bearing stays exact | m |
//! | range-sensor noise and dropouts | not in the paper: N(0, sigma) on each in-range reading, and a probability that a ray reads out of range | m, probability per ray and tick |
//!
//! Hit-point recognition failures belong to the controllers that recognise hit points
//! (`bugnav_core::algorithms::common::RecognitionFailures`).

use bugnav_core::rng::Pcg32;
use bugnav_core::{Range, Scan, Twist};

use crate::geometry::Vec2;
use crate::seeds::{Purpose, derive};

/// Odometry noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdometryNoise {
    /// The authors' model: the per-tick displacement estimate `0.035 v` gets Gaussian
    /// noise of `sigma_per_tick` metres, along the true heading, even when standing
    /// still. Levels as run: 0.05 to 0.20.
    AsCoded {
        /// Standard deviation of the per-tick displacement, m per tick.
        sigma_per_tick: f64,
    },
    /// Speed noise and heading-rate noise, in physical units: the estimate moves by
    /// `(0.35 v + N(0, sigma_speed)) dt` along a heading estimate whose error grows by
    /// `N(0, sigma_heading_rate) dt` a tick. The controller still reads the true heading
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
    odometry: Pcg32,
    distance: Pcg32,
    ranges: Pcg32,
    heading_error: f64,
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
            odometry: stream(ODOMETRY),
            distance: stream(DISTANCE),
            ranges: stream(RANGES),
            heading_error: 0.0,
        }
    }

    /// The model.
    pub fn model(&self) -> &NoiseModel {
        &self.model
    }

    /// The estimate's displacement this tick, from the previous command and the true
    /// heading. `step_per_unit` is the as-coded 0.035 m per tick per unit; `dt` the tick.
    pub fn odometry_step(
        &mut self,
        previous: Twist,
        heading: f64,
        step_per_unit: f64,
        dt: f64,
    ) -> Vec2 {
        match self.model.odometry {
            OdometryNoise::AsCoded { sigma_per_tick } => {
                let mut step = step_per_unit * previous.v;
                if sigma_per_tick > 0.0 {
                    step += sigma_per_tick * self.odometry.next_normal();
                }
                Vec2::from_angle(heading) * step
            }
            OdometryNoise::Velocity {
                sigma_speed,
                sigma_heading_rate,
            } => {
                let assumed_speed = step_per_unit / dt; // 0.35 m/s per unit
                let mut speed = assumed_speed * previous.v;
                if sigma_speed > 0.0 {
                    speed += sigma_speed * self.odometry.next_normal();
                }
                if sigma_heading_rate > 0.0 {
                    self.heading_error += sigma_heading_rate * dt * self.odometry.next_normal();
                }
                Vec2::from_angle(heading + self.heading_error) * (speed * dt)
            }
        }
    }

    /// The perceived range to the target.
    pub fn distance(&mut self, range: f64) -> f64 {
        if self.model.distance_sigma > 0.0 {
            range + self.model.distance_sigma * self.distance.next_normal()
        } else {
            range
        }
    }

    /// Applies range noise and dropouts to a scan (`max_range`: beyond it, out of range).
    pub fn scan(&mut self, mut scan: Scan, max_range: f64) -> Scan {
        let (sigma, dropout) = (self.model.range_sigma, self.model.range_dropout);
        if sigma <= 0.0 && dropout <= 0.0 {
            return scan;
        }
        for r in scan.rays.iter_mut() {
            if dropout > 0.0 && self.ranges.next_f64() < dropout {
                *r = Range::OutOfRange;
            } else if let (Range::Hit(d), true) = (*r, sigma > 0.0) {
                let noisy = (d + sigma * self.ranges.next_normal()).max(0.0);
                *r = if noisy <= max_range {
                    Range::Hit(noisy)
                } else {
                    Range::OutOfRange
                };
            }
        }
        scan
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
        let xs: Vec<f64> = (0..100_000).map(|_| s.distance(5.0)).collect();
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
        let clean = Scan {
            rays: [Range::Hit(1.0); 24],
        };
        let (mut dropped, mut values) = (0, Vec::new());
        for _ in 0..10_000 {
            for r in s.scan(clean, 2.0).rays {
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
        assert_eq!(quiet.scan(clean, 2.0), clean);
    }
}
