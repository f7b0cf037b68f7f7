//! The statistics of the report, written out (no statistics crate: each is a few lines,
//! and a test compares every one with numpy/scipy/statsmodels reference values in
//! `tests/reference/`).

use bugnav_core::rng::{Below, Pcg32};

/// z for a two-sided 95 % interval: the 0.975 quantile of the standard normal.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The 95 % Wilson score interval of a proportion `successes / n` (Wilson 1927), which
/// stays inside [0, 1] and behaves at 0 and n, unlike the normal approximation.
///
/// ```
/// let (lo, hi) = bugnav_report::stats::wilson(106, 209);
/// assert!(lo < 106.0 / 209.0 && 106.0 / 209.0 < hi);
/// ```
pub fn wilson(successes: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (successes as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

fn median_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// A box plot as the authors drew theirs (docs/as-run.md section 9: MATLAB `aboxplot` and
/// `quartile`).
#[derive(Clone, Debug, PartialEq)]
pub struct BoxStats {
    /// Median.
    pub median: f64,
    /// Lower hinge: the median of the values at or below the median.
    pub q1: f64,
    /// Upper hinge: the median of the values at or above the median.
    pub q3: f64,
    /// The smallest value at or above q1 - 1.5 IQR.
    pub lower_whisker: f64,
    /// The largest value at or below q3 + 1.5 IQR.
    pub upper_whisker: f64,
    /// Values beyond the whiskers, ascending.
    pub outliers: Vec<f64>,
    /// Mean (drawn as a circle).
    pub mean: f64,
    /// Number of values.
    pub n: usize,
}

/// Box-plot statistics with Tukey hinges, or `None` for no (finite) values.
///
/// ```
/// let b = bugnav_report::stats::box_stats(&[1.0, 2.0, 3.0, 4.0, 100.0]).unwrap();
/// assert_eq!((b.q1, b.median, b.q3), (2.0, 3.0, 4.0));
/// assert_eq!(b.outliers, vec![100.0]);
/// ```
pub fn box_stats(values: &[f64]) -> Option<BoxStats> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let median = median_sorted(&v);
    let lower: Vec<f64> = v.iter().copied().filter(|x| *x <= median).collect();
    let upper: Vec<f64> = v.iter().copied().filter(|x| *x >= median).collect();
    let (q1, q3) = (median_sorted(&lower), median_sorted(&upper));
    let iqr = q3 - q1;
    let (lo_fence, hi_fence) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
    let lower_whisker = v.iter().copied().find(|x| *x >= lo_fence).unwrap_or(v[0]);
    let upper_whisker = v
        .iter()
        .rev()
        .copied()
        .find(|x| *x <= hi_fence)
        .unwrap_or(v[v.len() - 1]);
    let outliers = v
        .iter()
        .copied()
        .filter(|x| *x < lower_whisker || *x > upper_whisker)
        .collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    Some(BoxStats {
        median,
        q1,
        q3,
        lower_whisker,
        upper_whisker,
        outliers,
        mean,
        n: v.len(),
    })
}

/// A fitted line `y = intercept + slope x`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Slope.
    pub slope: f64,
    /// Intercept.
    pub intercept: f64,
    /// R^2 (OLS) or McFadden's pseudo-R^2 (logistic).
    pub r2: f64,
}

/// Ordinary least squares of `y` on `x` with an intercept.
///
/// ```
/// let l = bugnav_report::stats::ols(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]).unwrap();
/// assert!((l.slope - 2.0).abs() < 1e-12 && (l.intercept - 1.0).abs() < 1e-12 && (l.r2 - 1.0).abs() < 1e-12);
/// ```
pub fn ols(x: &[f64], y: &[f64]) -> Option<Line> {
    let n = x.len() as f64;
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let syy: f64 = y.iter().map(|b| (b - my) * (b - my)).sum();
    if sxx == 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss_res: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let r2 = if syy == 0.0 { 1.0 } else { 1.0 - ss_res / syy };
    Some(Line {
        slope,
        intercept,
        r2,
    })
}

/// A logistic regression fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Logistic {
    /// Slope and intercept of the log-odds; `r2` is McFadden's 1 - LL / LL0.
    pub line: Line,
    /// Log-likelihood of the fit.
    pub loglik: f64,
    /// Log-likelihood of the intercept-only model.
    pub loglik_null: f64,
}

/// Logistic regression of the 0/1 outcomes `y` on `x`, by maximum likelihood (Newton's
/// method on the two parameters). `None` when the MLE does not exist (all outcomes
/// equal, or the data are separable) or does not converge.
pub fn logistic(x: &[f64], y: &[bool]) -> Option<Logistic> {
    let n = x.len();
    let k = y.iter().filter(|b| **b).count();
    if n != y.len() || n < 2 || k == 0 || k == n {
        return None;
    }
    let ll = |b0: f64, b1: f64| -> f64 {
        x.iter()
            .zip(y)
            .map(|(xi, yi)| {
                let eta = b0 + b1 * xi;
                // log(1 + e^eta), stable for large |eta|
                let log1pexp = if eta > 0.0 {
                    eta + (-eta).exp().ln_1p()
                } else {
                    eta.exp().ln_1p()
                };
                if *yi { eta - log1pexp } else { -log1pexp }
            })
            .sum()
    };
    let p0 = k as f64 / n as f64;
    let (mut b0, mut b1) = ((p0 / (1.0 - p0)).ln(), 0.0);
    let mut converged = false;
    for _ in 0..100 {
        let (mut g0, mut g1, mut h00, mut h01, mut h11) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (xi, yi) in x.iter().zip(y) {
            let p = 1.0 / (1.0 + (-(b0 + b1 * xi)).exp());
            let r = f64::from(u8::from(*yi)) - p;
            let w = p * (1.0 - p);
            g0 += r;
            g1 += r * xi;
            h00 += w;
            h01 += w * xi;
            h11 += w * xi * xi;
        }
        let det = h00 * h11 - h01 * h01;
        if det.abs() < 1e-300 {
            return None;
        }
        let (d0, d1) = ((h11 * g0 - h01 * g1) / det, (h00 * g1 - h01 * g0) / det);
        b0 += d0;
        b1 += d1;
        if !(b0.is_finite() && b1.is_finite()) || b1.abs() > 1e6 {
            return None;
        }
        if d0.abs() < 1e-12 * (1.0 + b0.abs()) && d1.abs() < 1e-12 * (1.0 + b1.abs()) {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    let loglik = ll(b0, b1);
    let loglik_null = k as f64 * p0.ln() + (n - k) as f64 * (1.0 - p0).ln();
    Some(Logistic {
        line: Line {
            slope: b1,
            intercept: b0,
            r2: 1.0 - loglik / loglik_null,
        },
        loglik,
        loglik_null,
    })
}

/// Resamples of the report's bootstrap tests (the paper's "sample size 10000").
pub const BOOTSTRAP_RESAMPLES: u32 = 10_000;
/// Significance level of the report's tests (an assumption: the paper states none).
pub const ALPHA: f64 = 0.05;

/// Two-sample bootstrap test that `a` and `b` come from one distribution, on the
/// difference of means: both samples are pooled, each of `resamples` resamples draws
/// |a| and |b| values with replacement from the pool, and the two-sided p-value is
/// (1 + #{|d*| >= |d|}) / (1 + resamples). Returns (d = mean a - mean b, p).
///
/// ```
/// use bugnav_core::rng::Pcg32;
/// let a = [1.0, 2.0, 3.0, 4.0, 5.0];
/// let (d, p) = bugnav_report::stats::bootstrap_mean_test(&a, &a, 2000, &mut Pcg32::new(1));
/// assert_eq!(d, 0.0);
/// assert!(p > 0.9);
/// ```
pub fn bootstrap_mean_test(a: &[f64], b: &[f64], resamples: u32, rng: &mut Pcg32) -> (f64, f64) {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    if a.is_empty() || b.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let d = mean(a) - mean(b);
    let pool: Vec<f64> = a.iter().chain(b).copied().collect();
    // `rng.below(m)`'s draws, its rejection threshold taken once.
    let draw = Below::new(pool.len() as u32);
    let fill = fill_for_this_cpu();
    // The resamples go in blocks of `BLOCK`: a block's draws are made first, in the
    // stream's order (each resample's |a| then its |b|), then its 2 x BLOCK sums side by
    // side, each added in its own order from -0.0 as `Iterator::sum` adds: the same sums
    // as one resample after the other, bit for bit, without each addition waiting on
    // the last.
    let per = pool.len();
    let mut draws = vec![0u32; per * BLOCK];
    let mut extreme = 0u32;
    let mut count = |(sa, sb): (f64, f64)| {
        let ds = sa / a.len() as f64 - sb / b.len() as f64;
        extreme += u32::from(ds.abs() >= d.abs() - 1e-12);
    };
    let mut left = resamples as usize;
    while left >= BLOCK {
        fill(&draw, rng, &mut draws);
        block_sums::<BLOCK>(&pool, &draws, a.len())
            .into_iter()
            .for_each(&mut count);
        left -= BLOCK;
    }
    for _ in 0..left {
        fill(&draw, rng, &mut draws[..per]);
        block_sums::<1>(&pool, &draws, a.len())
            .into_iter()
            .for_each(&mut count);
    }
    (d, (1.0 + extreme as f64) / (1.0 + resamples as f64))
}

/// Resamples of a bootstrap test summed side by side ([`bootstrap_mean_test`]).
const BLOCK: usize = 4;

/// How this CPU fills a buffer with draws: [`Below::fill_avx2`] where it has AVX2 (found
/// once), else [`Below::fill`]; the same draws either way.
fn fill_for_this_cpu() -> fn(&Below, &mut Pcg32, &mut [u32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (just checked).
        return |draw, rng, out| unsafe { draw.fill_avx2(rng, out) };
    }
    |draw, rng, out| draw.fill(rng, out)
}

/// The sums (a's, b's) of `K` resamples whose pool indices lie one after the other in
/// `draws`, each resample's `na` for a and then the rest of the pool's length for b:
/// each sum from -0.0 (the identity, where `Iterator::sum` starts) in its own order.
#[inline(always)]
fn block_sums<const K: usize>(pool: &[f64], draws: &[u32], na: usize) -> [(f64, f64); K] {
    let per = pool.len();
    let nb = per - na;
    let (mut sa, mut sb) = ([-0.0f64; K], [-0.0f64; K]);
    let at = |i: usize| pool[draws[i] as usize];
    let both = na.min(nb);
    for j in 0..both {
        for q in 0..K {
            sa[q] += at(q * per + j);
            sb[q] += at(q * per + na + j);
        }
    }
    for j in both..na {
        for (q, s) in sa.iter_mut().enumerate() {
            *s += at(q * per + j);
        }
    }
    for j in both..nb {
        for (q, s) in sb.iter_mut().enumerate() {
            *s += at(q * per + na + j);
        }
    }
    core::array::from_fn(|q| (sa[q], sb[q]))
}

/// [`bootstrap_mean_test`] of each `(a, b, seed)`, its stream `Pcg32::new(seed)`, on
/// `threads` threads (at most one a test), each taking the next test not yet taken: the
/// same results, in the same order, as running them one after the other.
///
/// ```
/// use bugnav_core::rng::Pcg32;
/// use bugnav_report::stats::{bootstrap_mean_test, bootstrap_mean_tests};
/// let (a, b) = ([1.0, 2.0, 3.0], [2.0, 4.0, 6.0, 8.0]);
/// let jobs = [(&a[..], &b[..], 7), (&b[..], &a[..], 8), (&a[..], &a[..], 9)];
/// let all = bootstrap_mean_tests(&jobs, 500, 2);
/// for (job, got) in jobs.iter().zip(&all) {
///     assert_eq!(*got, bootstrap_mean_test(job.0, job.1, 500, &mut Pcg32::new(job.2)));
/// }
/// ```
pub fn bootstrap_mean_tests(
    jobs: &[(&[f64], &[f64], u64)],
    resamples: u32,
    threads: usize,
) -> Vec<(f64, f64)> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let results = std::sync::Mutex::new(vec![(f64::NAN, f64::NAN); jobs.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, jobs.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(a, b, seed)) = jobs.get(i) else {
                        break;
                    };
                    let r = bootstrap_mean_test(a, b, resamples, &mut Pcg32::new(seed));
                    results.lock().expect("a test does not panic")[i] = r;
                }
            });
        }
    });
    results.into_inner().expect("a test does not panic")
}

/// The standard normal distribution function, Φ(z) = erfc(-z / √2) / 2.
///
/// ```
/// use bugnav_report::stats::normal_cdf;
/// assert_eq!(normal_cdf(0.0), 0.5);
/// assert!((normal_cdf(1.959_963_984_540_054) - 0.975).abs() < 1e-12);
/// ```
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / core::f64::consts::SQRT_2)
}

/// Successes out of trials: one cell of a study (an algorithm at one noise level).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Count {
    /// Successful episodes.
    pub successes: u64,
    /// Episodes.
    pub n: u64,
}

impl Count {
    /// The success rate (NaN without episodes).
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.n as f64
    }
    /// The binomial variance of the rate, p (1 - p) / n.
    pub fn variance(&self) -> f64 {
        let p = self.rate();
        p * (1.0 - p) / self.n as f64
    }
}

/// A z statistic and its one-sided p-value, P(Z <= z) under the null: small when the
/// evidence is for "less than".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZTest {
    /// The statistic.
    pub z: f64,
    /// One-sided p-value for the alternative "below", Φ(z).
    pub p_below: f64,
}

impl ZTest {
    fn new(z: f64) -> ZTest {
        ZTest {
            z,
            p_below: normal_cdf(z),
        }
    }
    /// The one-sided p-value for the alternative "above", 1 - Φ(z).
    pub fn p_above(&self) -> f64 {
        normal_cdf(-self.z)
    }
}

/// Two-proportion z-test with the pooled variance (the textbook test of equal rates):
/// z = (p_a - p_b) / sqrt(p (1 - p) (1/n_a + 1/n_b)), p the pooled rate. NaN z when the
/// pooled rate is 0 or 1 (the rates are then equal).
///
/// ```
/// use bugnav_report::stats::{two_proportion, Count};
/// let t = two_proportion(Count { successes: 60, n: 100 }, Count { successes: 90, n: 100 });
/// assert!(t.z < -4.0 && t.p_below < 1e-5);
/// ```
pub fn two_proportion(a: Count, b: Count) -> ZTest {
    let pooled = (a.successes + b.successes) as f64 / (a.n + b.n) as f64;
    let se = (pooled * (1.0 - pooled) * (1.0 / a.n as f64 + 1.0 / b.n as f64)).sqrt();
    ZTest::new((a.rate() - b.rate()) / se)
}

/// Whether the drop of one rate between two levels differs from another's: z of
/// (a0 - a1) - (b0 - b1) with the unpooled variances of the four rates added (a
/// difference-in-differences of proportions, treating the four cells as independent
/// samples). Positive z: `a` drops more.
///
/// ```
/// use bugnav_report::stats::{drop_difference, Count};
/// let c = |k| Count { successes: k, n: 200 };
/// let t = drop_difference([c(180), c(120)], [c(180), c(175)]);
/// assert!(t.z > 5.0 && t.p_above() < 1e-6);
/// ```
pub fn drop_difference(a: [Count; 2], b: [Count; 2]) -> ZTest {
    let d = (a[0].rate() - a[1].rate()) - (b[0].rate() - b[1].rate());
    let se = (a[0].variance() + a[1].variance() + b[0].variance() + b[1].variance()).sqrt();
    ZTest::new(d / se)
}

/// The Cochran-Armitage test for a trend in proportions over ordered levels `x` (the
/// noise levels): T = Σ x_i (r_i - n_i p), Var T = p (1 - p) (Σ n_i x_i² - (Σ n_i x_i)² / N),
/// z = T / sqrt(Var T). Negative z: the rate falls as x grows.
///
/// ```
/// use bugnav_report::stats::{cochran_armitage, Count};
/// let c = |k| Count { successes: k, n: 100 };
/// let t = cochran_armitage(&[0.0, 1.0, 2.0], &[c(90), c(80), c(70)]);
/// assert!(t.z < -3.0 && t.p_below < 0.001);
/// ```
pub fn cochran_armitage(x: &[f64], counts: &[Count]) -> ZTest {
    let big_n: f64 = counts.iter().map(|c| c.n as f64).sum();
    let p = counts.iter().map(|c| c.successes as f64).sum::<f64>() / big_n;
    let t: f64 = x
        .iter()
        .zip(counts)
        .map(|(x, c)| x * (c.successes as f64 - c.n as f64 * p))
        .sum();
    let sx: f64 = x.iter().zip(counts).map(|(x, c)| c.n as f64 * x).sum();
    let sxx: f64 = x.iter().zip(counts).map(|(x, c)| c.n as f64 * x * x).sum();
    let var = p * (1.0 - p) * (sxx - sx * sx / big_n);
    ZTest::new(t / var.sqrt())
}

/// Two one-sided tests (TOST) that two rates are equivalent within `margin`: the
/// p-value of rejecting both |p_a - p_b| >= margin nulls, with the unpooled normal
/// approximation; small when the rates are shown to be within the margin. Returns the
/// difference and the p-value.
///
/// ```
/// use bugnav_report::stats::{equivalence, Count};
/// let c = |k| Count { successes: k, n: 400 };
/// let (d, p) = equivalence(c(360), c(356), 0.1);
/// assert!((d - 0.01).abs() < 1e-12 && p < 1e-4); // z = -4.15 against the nearer margin
/// assert!(equivalence(c(360), c(300), 0.1).1 > 0.5);
/// ```
pub fn equivalence(a: Count, b: Count, margin: f64) -> (f64, f64) {
    let d = a.rate() - b.rate();
    let se = (a.variance() + b.variance()).sqrt();
    if se == 0.0 {
        return (d, if d.abs() < margin { 0.0 } else { 1.0 });
    }
    let lower = normal_cdf(-(d + margin) / se); // H0: d <= -margin
    let upper = normal_cdf((d - margin) / se); // H0: d >= margin
    (d, lower.max(upper))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bootstrap as first written, one resample and one draw at a time: what
    /// [`bootstrap_mean_test`]'s blocks must give bit for bit.
    fn one_at_a_time(a: &[f64], b: &[f64], resamples: u32, rng: &mut Pcg32) -> (f64, f64) {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let d = mean(a) - mean(b);
        let pool: Vec<f64> = a.iter().chain(b).copied().collect();
        let mut extreme = 0u32;
        for _ in 0..resamples {
            let m = pool.len() as u32;
            let sa: f64 = (0..a.len()).map(|_| pool[rng.below(m) as usize]).sum();
            let sb: f64 = (0..b.len()).map(|_| pool[rng.below(m) as usize]).sum();
            let ds = sa / a.len() as f64 - sb / b.len() as f64;
            if ds.abs() >= d.abs() - 1e-12 {
                extreme += 1;
            }
        }
        (d, (1.0 + extreme as f64) / (1.0 + resamples as f64))
    }

    #[test]
    fn block_sums_are_the_sums_in_order_bit_for_bit() {
        let mut r = Pcg32::new(3);
        for (na, nb) in [(1, 1), (2, 7), (7, 2), (33, 33), (100, 5)] {
            let per = na + nb;
            // Values of many scales and both signs, so that another order of the
            // additions would round otherwise; a -0.0, so that the start shows.
            let mut pool: Vec<f64> = (0..per)
                .map(|_| (r.next_f64() - 0.3) * 10f64.powi(r.below(9) as i32 - 4))
                .collect();
            pool[0] = -0.0;
            let draws: Vec<u32> = (0..per * BLOCK).map(|_| r.below(per as u32)).collect();
            let in_order = |range: std::ops::Range<usize>| -> f64 {
                draws[range].iter().map(|&i| pool[i as usize]).sum()
            };
            for (q, (sa, sb)) in block_sums::<BLOCK>(&pool, &draws, na)
                .into_iter()
                .enumerate()
            {
                let want = (
                    in_order(q * per..q * per + na),
                    in_order(q * per + na..(q + 1) * per),
                );
                assert_eq!(
                    (sa.to_bits(), sb.to_bits()),
                    (want.0.to_bits(), want.1.to_bits()),
                    "{na} + {nb}, resample {q}"
                );
            }
            let zeros = vec![0u32; per];
            let (sa, _) = block_sums::<1>(&pool, &zeros, na)[0];
            assert_eq!(
                sa.to_bits(),
                (-0.0f64).to_bits(),
                "a sum of -0.0 alone stays -0.0"
            );
        }
    }

    #[test]
    fn the_blocked_bootstrap_is_the_one_at_a_time_bootstrap() {
        let mut data = Pcg32::new(77);
        // Sizes equal and not, single values; resample counts that are and are not
        // multiples of the block.
        for (na, nb) in [(1, 1), (1, 9), (9, 1), (40, 40), (37, 120), (300, 17)] {
            for resamples in [1, 3, 4, 5, 203] {
                let mut v = |n: usize| -> Vec<f64> {
                    (0..n)
                        .map(|_| data.next_f64() * 10f64.powi(data.below(7) as i32 - 3))
                        .collect()
                };
                let (a, b) = (v(na), v(nb));
                let seed = (na * 1000 + nb) as u64 ^ u64::from(resamples);
                let (mut fast, mut slow) = (Pcg32::new(seed), Pcg32::new(seed));
                let got = bootstrap_mean_test(&a, &b, resamples, &mut fast);
                let want = one_at_a_time(&a, &b, resamples, &mut slow);
                assert_eq!(
                    (got.0.to_bits(), got.1.to_bits()),
                    (want.0.to_bits(), want.1.to_bits()),
                    "|a| {na}, |b| {nb}, {resamples} resamples"
                );
                assert_eq!(fast, slow, "the stream's place after the test");
            }
        }
    }
}
