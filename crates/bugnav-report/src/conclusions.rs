//! The paper's conclusions, tested on a run's data.
//!
//! The paper draws its conclusions from the figures of sections 5 and 6 and states
//! them in its discussion and conclusion; it tests none of them. Each [`Claim`] here
//! is one of those statements, with the test that decides it on the rows of the
//! matching experiment of the study (all map sets pooled), at [`ALPHA`]:
//!
//! - "X is lower/higher than Y" claims use one-sided two-proportion z-tests, or a
//!   difference-in-differences z-test for "hurt more than" (the drop of the success
//!   rate from the noise-free level to the highest level);
//! - "noise lowers the success rate" claims use the Cochran-Armitage trend test;
//! - "no effect" claims use two one-sided tests (TOST) of equivalence within
//!   [`EQUIVALENCE_MARGIN`];
//! - the trajectory-length claim uses the report's two-sample bootstrap test.
//!
//! A claim about several algorithms ("every bug") holds when every part does: an
//! intersection-union test, whose p-value is the largest of the parts' and which
//! needs no correction for multiplicity. Verdicts: `holds` (the claimed direction is
//! significant), `fails` (the opposite direction is significant; for a no-effect
//! claim, a significant difference), `inconclusive` (neither). A claim whose
//! experiment, algorithms or levels the study lacks is left out.
//!
//! The tests treat episodes as independent. They are not quite: each algorithm and
//! level runs in the same environments. The pairing would make the tests sharper, so
//! the p-values here err on the side of `inconclusive`.

use bugnav_core::rng::Pcg32;
use bugnav_study::row::Row;
use bugnav_study::study::{Experiment, Study};

use crate::stats::{
    ALPHA, Count, ZTest, bootstrap_mean_test, cochran_armitage, drop_difference, equivalence,
    two_proportion,
};

/// Equivalence margin of the "no effect" claims: rates within 10 percentage points.
pub const EQUIVALENCE_MARGIN: f64 = 0.10;

/// A claim's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The data support the claim at alpha.
    Holds,
    /// The data support the opposite at alpha.
    Fails,
    /// Neither.
    Inconclusive,
}

impl Verdict {
    /// `holds`, `fails` or `inconclusive`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Fails => "fails",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

/// One claim of the paper, tested.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// The claim, in words, with where the paper makes it.
    pub claim: String,
    /// The experiment whose rows decide it.
    pub experiment: String,
    /// The test, in words.
    pub test: String,
    /// The statistic (of the weakest part, for a claim with several).
    pub statistic: String,
    /// The p-value for the claim (for "every" claims the largest of the parts').
    pub p_value: f64,
    /// The verdict at [`ALPHA`].
    pub verdict: Verdict,
}

/// Successes per (cell, algorithm) of one experiment.
struct Cells<'a> {
    e: &'a Experiment,
    counts: Vec<Vec<Count>>, // [cell][algorithm]
}

impl<'a> Cells<'a> {
    fn new(e: &'a Experiment, rows: &[Row]) -> Cells<'a> {
        let mut counts = vec![vec![Count::default(); e.algorithms.len()]; e.cells.len()];
        for r in rows.iter().filter(|r| r.experiment == e.name) {
            let (Some(c), Some(a)) = (
                e.cells.iter().position(|c| *c == r.noise),
                e.algorithms.iter().position(|a| a.name == r.algorithm),
            ) else {
                continue;
            };
            counts[c][a].n += 1;
            counts[c][a].successes += u64::from(r.success);
        }
        Cells { e, counts }
    }
    fn algo(&self, name: &str) -> Option<usize> {
        self.e.algorithms.iter().position(|a| a.name == name)
    }
    /// The counts of `name` at every level, if it ran and every level has episodes.
    fn series(&self, name: &str) -> Option<Vec<Count>> {
        let a = self.algo(name)?;
        let s: Vec<Count> = self.counts.iter().map(|c| c[a]).collect();
        s.iter().all(|c| c.n > 0).then_some(s)
    }
    /// The counts at the first (noise-free) and the last (highest) level.
    fn ends(&self, name: &str) -> Option<[Count; 2]> {
        let s = self.series(name)?;
        (s.len() >= 2).then(|| [s[0], s[s.len() - 1]])
    }
    /// The swept levels, if the experiment sweeps one axis.
    fn levels(&self) -> Option<Vec<f64>> {
        match self.e.varying.as_slice() {
            &[k] => Some(self.e.cells.iter().map(|c| c.values()[k]).collect()),
            _ => None,
        }
    }
}

/// The verdict of a one-sided p-value for the claim and one for its opposite.
fn verdict(p_claim: f64, p_opposite: f64) -> Verdict {
    if p_claim < ALPHA {
        Verdict::Holds
    } else if p_opposite < ALPHA {
        Verdict::Fails
    } else {
        Verdict::Inconclusive
    }
}

fn pct(c: Count) -> String {
    format!("{:.1} %", 100.0 * c.rate())
}

/// An intersection-union test: every part must show the claimed direction. `parts`
/// are (label, test) with the claim "z below 0" when `below`, else "above". The
/// weakest part (largest p) decides; the claim fails if some part shows the opposite.
fn all_parts(parts: &[(String, ZTest)], below: bool) -> Option<(String, f64, Verdict)> {
    let p = |t: &ZTest| if below { t.p_below } else { t.p_above() };
    let q = |t: &ZTest| if below { t.p_above() } else { t.p_below };
    let weakest = parts
        .iter()
        .filter(|(_, t)| t.z.is_finite())
        .max_by(|a, b| p(&a.1).total_cmp(&p(&b.1)))?;
    if parts.iter().any(|(_, t)| !t.z.is_finite()) {
        return Some((
            "a part has no variance".into(),
            f64::NAN,
            Verdict::Inconclusive,
        ));
    }
    let p_claim = p(&weakest.1);
    let p_opposite = parts.iter().map(|(_, t)| q(t)).fold(1.0, f64::min);
    Some((
        format!("z = {:.2} (weakest: {})", weakest.1.z, weakest.0),
        p_claim,
        verdict(p_claim, p_opposite),
    ))
}

/// "Noise lowers `algo`'s success rate": a one-sided Cochran-Armitage test over the
/// experiment's levels.
fn trend(cells: &Cells, algo: &str) -> Option<(String, f64, Verdict)> {
    let (x, s) = (cells.levels()?, cells.series(algo)?);
    let t = cochran_armitage(&x, &s);
    Some((
        format!("z = {:.2} ({} -> {})", t.z, pct(s[0]), pct(s[s.len() - 1])),
        t.p_below,
        verdict(t.p_below, t.p_above()),
    ))
}

/// "Noise hurts `a` more than `b`": a one-sided difference-in-differences test of their
/// drops from the first level to the last.
fn drop_more(cells: &Cells, a: &str, b: &str) -> Option<(String, f64, Verdict)> {
    let (da, db) = (cells.ends(a)?, cells.ends(b)?);
    let t = drop_difference(da, db);
    Some((
        format!(
            "z = {:.2} ({a} {} -> {}, {b} {} -> {})",
            t.z,
            pct(da[0]),
            pct(da[1]),
            pct(db[0]),
            pct(db[1])
        ),
        t.p_above(),
        verdict(t.p_above(), t.p_below),
    ))
}

/// Tests the paper's claims on `rows` of `study`; `resamples` for the bootstrap test.
///
/// ```
/// let study = bugnav_study::presets::preset("smoke").unwrap();
/// // The smoke study has none of the paper's experiments: no claim applies.
/// assert!(bugnav_report::conclusions::test_claims(&study, &[], 100).is_empty());
/// ```
pub fn test_claims(study: &Study, rows: &[Row], resamples: u32) -> Vec<Claim> {
    // An experiment of the paper's name, whose first level is noise-free as the paper's
    // are (the claims compare against it); one that starts above 0 (the survey's noise
    // experiments, whose level 0 is another experiment) is left out.
    let find = |name: &str| {
        study
            .experiments
            .iter()
            .find(|e| e.name == name)
            .filter(|e| {
                e.cells
                    .first()
                    .is_some_and(|c| c.values().iter().all(|v| *v == 0.0))
            })
            .map(|e| Cells::new(e, rows))
    };
    let mut out = Vec::new();
    let mut push =
        |claim: &str, experiment: &str, test: &str, r: Option<(String, f64, Verdict)>| {
            if let Some((statistic, p_value, verdict)) = r {
                out.push(Claim {
                    claim: claim.into(),
                    experiment: experiment.into(),
                    test: test.into(),
                    statistic,
                    p_value,
                    verdict,
                });
            }
        };
    let bugs = ["com", "com1", "bug2", "alg1", "alg2"];

    if let Some(cells) = find("perfect") {
        let at = |name: &str| cells.series(name).map(|s| s[0]);
        // Fig. 12(a): the wall follower only reaches the goal by chance.
        let parts: Option<Vec<(String, ZTest)>> = bugs
            .iter()
            .map(|b| Some((b.to_string(), two_proportion(at("wf")?, at(b)?))))
            .collect();
        push(
            "With perfect localisation the wall follower alone rarely reaches the goal: less often than every bug (section 5.1, Fig. 12a)",
            "perfect",
            "one-sided two-proportion z-tests, wf < each bug; intersection-union",
            parts.and_then(|p| all_parts(&p, true)),
        );
        // Com, without memory, is the weakest bug.
        let parts: Option<Vec<(String, ZTest)>> = bugs[1..]
            .iter()
            .map(|b| Some((b.to_string(), two_proportion(at("com")?, at(b)?))))
            .collect();
        push(
            "With perfect localisation Com, which has no memory, succeeds least often of the bugs (about 60 %; section 5.1)",
            "perfect",
            "one-sided two-proportion z-tests, com < each other bug; intersection-union",
            parts.and_then(|p| all_parts(&p, true)),
        );
        // Angle bugs have shorter paths than M-line bugs.
        let lengths = |names: &[&str]| -> Vec<f64> {
            rows.iter()
                .filter(|r| r.experiment == "perfect" && names.contains(&r.algorithm.as_str()))
                .map(|r| r.normalized_length)
                .filter(|x| x.is_finite())
                .collect()
        };
        let (angle, mline) = (lengths(&["com1", "alg2"]), lengths(&["bug2", "alg1"]));
        if !angle.is_empty() && !mline.is_empty() {
            let (d, p) = bootstrap_mean_test(&angle, &mline, resamples, &mut Pcg32::new(2019));
            let v = match (d < 0.0, p < ALPHA) {
                (true, true) => Verdict::Holds,
                (false, true) => Verdict::Fails,
                _ => Verdict::Inconclusive,
            };
            push(
                "With perfect localisation Com1 and Alg2 (which leave the wall whenever the way is free) have shorter trajectories than Bug2 and Alg1 (which leave only on the M-line) (section 5.1, Fig. 12b)",
                "perfect",
                &format!(
                    "two-sample bootstrap test of mean length / A*, all runs, {resamples} resamples, two-sided, direction from the sign"
                ),
                Some((format!("mean difference = {d:.3}"), p, v)),
            );
        }
    }

    if let Some(cells) = find("odometry") {
        if let Some(x) = cells.levels() {
            let parts: Option<Vec<(String, ZTest)>> = bugs
                .iter()
                .map(|b| Some((b.to_string(), cochran_armitage(&x, &cells.series(b)?))))
                .collect();
            push(
                "Odometry drift lowers the success rate of every bug (section 5.2, Fig. 14a)",
                "odometry",
                "one-sided Cochran-Armitage trend tests, decreasing, per bug; intersection-union",
                parts.and_then(|p| all_parts(&p, true)),
            );
        }
        let drop = |b: &str| cells.ends(b);
        if let Some(com) = drop("com") {
            let parts: Option<Vec<(String, ZTest)>> = bugs[1..]
                .iter()
                .map(|b| Some((b.to_string(), drop_difference(drop(b)?, com))))
                .collect();
            push(
                "Com, the simplest bug, is the one least hurt by odometry drift (section 6.2, conclusion)",
                "odometry",
                "one-sided difference-in-differences z-tests: each other bug's drop (no drift to the highest) exceeds Com's; intersection-union",
                parts.and_then(|p| all_parts(&p, false)),
            );
        }
        // M-line bugs suffer more than angle bugs: pooled drops.
        let pooled = |names: &[&str]| -> Option<[Count; 2]> {
            let mut sum = [Count::default(); 2];
            for b in names {
                let [a, z] = drop(b)?;
                sum[0].successes += a.successes;
                sum[0].n += a.n;
                sum[1].successes += z.successes;
                sum[1].n += z.n;
            }
            Some(sum)
        };
        if let (Some(m), Some(a)) = (pooled(&["bug2", "alg1"]), pooled(&["com", "com1", "alg2"])) {
            let t = drop_difference(m, a);
            push(
                "The M-line bugs (Bug2, Alg1) suffer more from odometry drift than the angle bugs (Com, Com1, Alg2) (section 6.2)",
                "odometry",
                "one-sided difference-in-differences z-test of the pooled drops, no drift to the highest",
                Some((
                    format!(
                        "z = {:.2} (M-line {} -> {}, angle {} -> {})",
                        t.z,
                        pct(m[0]),
                        pct(m[1]),
                        pct(a[0]),
                        pct(a[1])
                    ),
                    t.p_above(),
                    verdict(t.p_above(), t.p_below),
                )),
            );
        }
    }

    if let Some(cells) = find("false_positive") {
        push(
            "False positives of hit-point recognition lower Alg1's success rate (section 5.3, Fig. 16b)",
            "false_positive",
            "one-sided Cochran-Armitage trend test, decreasing",
            trend(&cells, "alg1"),
        );
        push(
            "False positives hurt Alg1 more than Alg2, whose freer leave condition makes it hardly sensitive (section 5.3, section 6.2)",
            "false_positive",
            "one-sided difference-in-differences z-test of the drops, no false positives to the highest rate",
            drop_more(&cells, "alg1", "alg2"),
        );
    }

    if let Some(cells) = find("false_negative") {
        let parts: Option<Vec<(String, f64, f64, ZTest)>> = ["alg1", "alg2"]
            .iter()
            .map(|b| {
                let [a, z] = cells.ends(b)?;
                let (d, p) = equivalence(a, z, EQUIVALENCE_MARGIN);
                Some((b.to_string(), d, p, two_proportion(a, z)))
            })
            .collect();
        if let Some(parts) = parts {
            let weakest = parts
                .iter()
                .max_by(|a, b| a.2.total_cmp(&b.2))
                .expect("two parts");
            let p_claim = weakest.2;
            let different = parts
                .iter()
                .any(|(_, _, _, t)| t.p_below.min(t.p_above()) < ALPHA / 2.0);
            let v = if p_claim < ALPHA {
                Verdict::Holds
            } else if different {
                Verdict::Fails
            } else {
                Verdict::Inconclusive
            };
            push(
                "False negatives have no effect on the success of Alg1 and Alg2: never recognising a hit point (p = 1) does as well as always (section 5.3, Fig. 16d)",
                "false_negative",
                &format!(
                    "two one-sided tests (TOST) of equivalence within {:.0} percentage points, first level vs last, per algorithm; intersection-union; fails if a two-sided two-proportion test finds a difference",
                    100.0 * EQUIVALENCE_MARGIN
                ),
                Some((
                    format!(
                        "difference = {:.1} points (weakest: {})",
                        100.0 * weakest.1,
                        weakest.0
                    ),
                    p_claim,
                    v,
                )),
            );
        }
    }

    if let Some(cells) = find("distance_noise") {
        push(
            "Distance-to-target noise lowers Com1's success rate (section 5.4, Fig. 18b)",
            "distance_noise",
            "one-sided Cochran-Armitage trend test, decreasing",
            trend(&cells, "com1"),
        );
        push(
            "Distance-to-target noise hurts Com1 more than Alg2, which can fall back on its stored hit points (section 5.4, section 6.2)",
            "distance_noise",
            "one-sided difference-in-differences z-test of the drops, no noise to the highest sigma",
            drop_more(&cells, "com1", "alg2"),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of the paper's false-positive experiment with chosen success counts.
    fn rows(study: &Study, successes: &[(&str, usize, u64)]) -> Vec<Row> {
        let e = study
            .experiments
            .iter()
            .find(|e| e.name == "false_positive")
            .unwrap();
        let mut out = Vec::new();
        for &(algo, cell, k) in successes {
            for j in 0..100 {
                out.push(Row {
                    experiment: e.name.clone(),
                    algorithm: algo.into(),
                    noise: e.cells[cell],
                    success: j < k,
                    normalized_length: 2.0,
                    ..Row::default()
                });
            }
        }
        out
    }

    fn fp_claims(successes: &[(&str, usize, u64)]) -> Vec<Claim> {
        let study = bugnav_study::presets::preset("paper").unwrap();
        let r = rows(&study, successes);
        test_claims(&study, &r, 100)
            .into_iter()
            .filter(|c| c.experiment == "false_positive")
            .collect()
    }

    #[test]
    fn the_false_positive_claims_follow_the_data() {
        // Alg1 falls 90 -> 60 %, Alg2 stays at 90 %: both claims hold.
        let mut s: Vec<(&str, usize, u64)> = Vec::new();
        for c in 0..6 {
            s.push(("alg1", c, 90 - 6 * c as u64));
            s.push(("alg2", c, 90));
        }
        let claims = fp_claims(&s);
        assert_eq!(claims.len(), 2);
        assert!(
            claims.iter().all(|c| c.verdict == Verdict::Holds),
            "{claims:#?}"
        );
        // Flat data: inconclusive.
        let flat: Vec<(&str, usize, u64)> = (0..6)
            .flat_map(|c| [("alg1", c, 85), ("alg2", c, 85)])
            .collect();
        assert!(
            fp_claims(&flat)
                .iter()
                .all(|c| c.verdict == Verdict::Inconclusive)
        );
        // Alg1 rising and Alg2 falling: both fail.
        let mut s: Vec<(&str, usize, u64)> = Vec::new();
        for c in 0..6 {
            s.push(("alg1", c, 60 + 6 * c as u64));
            s.push(("alg2", c, 90 - 6 * c as u64));
        }
        assert!(fp_claims(&s).iter().all(|c| c.verdict == Verdict::Fails));
    }

    #[test]
    fn claims_need_their_experiment() {
        let study = bugnav_study::presets::preset("paper").unwrap();
        assert!(test_claims(&study, &[], 10).is_empty());
    }
}
