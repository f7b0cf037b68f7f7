//! The survey's pages: every algorithm under every condition of a study that names a
//! noise-free baseline experiment (`[report] baseline = "perfect"`, as the `survey`
//! preset does; docs/survey-study.md).
//!
//! A *condition* is the baseline, or one level of one noise axis. For each, the
//! algorithms are ranked by success rate, with 95 % Wilson intervals, and grouped: every
//! pair is compared by McNemar's exact test, paired by environment (all experiments of a
//! survey run the same maps), the p-values of a condition are Holm-corrected together,
//! and algorithms whose difference is not significant share a letter (a compact letter
//! display, built by insert-and-absorb). An algorithm that cannot sense a condition's
//! noise is not run under it: its runs would be its baseline runs over again, with
//! other seeds only (docs/as-run.md section 4.2: at one seed they are the same bit for
//! bit), so its baseline runs are carried over, as a sample of the same outcomes, and
//! marked.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

use bugnav_sim::registry::{self, AlgorithmInfo, NoiseInput};
use bugnav_sim::sensors::SensorConfig;
use bugnav_study::row::Row;
use bugnav_study::study::{AXES, Study};

use crate::charts::{LinePanel, Point, Series, esc, line_panels, scatter};
use crate::report::{Table, fmt};
use crate::stats::{ALPHA, wilson};

/// The test behind the groups, in words (tables, captions, conclusions).
pub const GROUP_TEST: &str =
    "McNemar's exact test, paired by environment, Holm-corrected over the condition's pairs";

/// One condition: the baseline (`axis` None) or one level of a noise axis.
struct Condition {
    experiment: usize,
    cell: usize,
    axis: Option<usize>,
    level: f64,
}

impl Condition {
    fn label(&self) -> String {
        match self.axis {
            None => "no noise".into(),
            Some(k) => format!("{} = {}", AXES[k], self.level),
        }
    }
}

/// One algorithm's episodes in one condition: success by (environment, trial).
struct Sample {
    outcomes: BTreeMap<(u64, u64), bool>,
    /// The baseline's runs, carried over: the algorithm cannot sense this noise.
    carried: bool,
}

impl Sample {
    fn successes(&self) -> u64 {
        self.outcomes.values().filter(|s| **s).count() as u64
    }
    fn n(&self) -> u64 {
        self.outcomes.len() as u64
    }
    fn rate(&self) -> f64 {
        100.0 * self.successes() as f64 / self.n().max(1) as f64
    }
}

/// One algorithm's place in a condition's ranking.
struct Ranked {
    algorithm: usize,
    letters: String,
}

/// A condition's ranking: the algorithms by falling success rate, their groups, and
/// the pairwise tests.
struct Ranking {
    order: Vec<Ranked>,
    /// (a, b, discordant a-only, discordant b-only, p, Holm-adjusted p).
    pairs: Vec<(usize, usize, u64, u64, f64, f64)>,
}

impl Ranking {
    /// The group letters of algorithm `a` ("" if it is not ranked here).
    fn letters_of(&self, a: usize) -> &str {
        self.order
            .iter()
            .find(|r| r.algorithm == a)
            .map_or("", |r| r.letters.as_str())
    }
}

/// The environments where only `a` reached the goal and where only `b` did, over the
/// (environment, trial) pairs both ran: the discordant pairs of McNemar's test.
fn discordant(a: &Sample, b: &Sample) -> (u64, u64) {
    let (mut only_a, mut only_b) = (0, 0);
    for (key, ok_a) in &a.outcomes {
        match (ok_a, b.outcomes.get(key)) {
            (true, Some(false)) => only_a += 1,
            (false, Some(true)) => only_b += 1,
            _ => {}
        }
    }
    (only_a, only_b)
}

/// The two-sided exact McNemar p-value of `b` and `c` discordant pairs: twice the lower
/// binomial tail of min(b, c) in b + c fair trials, at most 1 (1 with no discordant
/// pair).
///
/// ```
/// use bugnav_report::survey::mcnemar_exact;
/// assert_eq!(mcnemar_exact(0, 0), 1.0);
/// assert!((mcnemar_exact(0, 5) - 0.0625).abs() < 1e-12); // 2 / 2^5
/// assert!((mcnemar_exact(7, 7) - 1.0).abs() < 1e-12);
/// ```
pub fn mcnemar_exact(b: u64, c: u64) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let m = b.min(c);
    // P(X = k) for X ~ Bin(n, 1/2), each term from the last in log space (no factorial
    // overflows), the terms summed as they are.
    let mut lp = -(n as f64) * std::f64::consts::LN_2;
    let mut tail = lp.exp();
    for k in 0..m {
        lp += ((n - k) as f64).ln() - ((k + 1) as f64).ln();
        tail += lp.exp();
    }
    (2.0 * tail).min(1.0)
}

/// Holm's step-down adjustment of `p`, in the same order: the adjusted p-value of the
/// k-th smallest is the largest of (m - j + 1) p_(j) over j <= k, at most 1.
///
/// ```
/// let adj = bugnav_report::survey::holm(&[0.01, 0.04, 0.03]);
/// assert_eq!(adj, vec![0.03, 0.06, 0.06]);
/// ```
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|a, b| p[*a].total_cmp(&p[*b]).then(a.cmp(b)));
    let mut out = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (j, &i) in order.iter().enumerate() {
        running = running.max(((m - j) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

/// The compact letter display of `n` items ranked 0 (best) to n - 1, where `different`
/// lists the pairs that differ significantly: items sharing a letter do not. Built by
/// insert-and-absorb (Piepho 2004): start with one group of all; split every group that
/// holds both items of a different pair; drop groups inside others. Letters go to the
/// groups in the order of their best item, so that the best group is "a".
///
/// ```
/// let letters = bugnav_report::survey::letters(3, &[(0, 2)]);
/// assert_eq!(letters, vec!["a", "ab", "b"]);
/// ```
pub fn letters(n: usize, different: &[(usize, usize)]) -> Vec<String> {
    let mut groups: Vec<Vec<bool>> = vec![vec![true; n]];
    for &(i, j) in different {
        let mut next = Vec::new();
        for g in groups {
            if g[i] && g[j] {
                let (mut a, mut b) = (g.clone(), g);
                a[i] = false;
                b[j] = false;
                next.extend([a, b]);
            } else {
                next.push(g);
            }
        }
        // Absorb: a group whose items all lie in another is redundant.
        let inside = |a: &Vec<bool>, b: &Vec<bool>| (0..n).all(|k| !a[k] || b[k]);
        let mut kept: Vec<Vec<bool>> = Vec::new();
        for (k, g) in next.iter().enumerate() {
            let redundant = next
                .iter()
                .enumerate()
                .any(|(h, o)| h != k && inside(g, o) && (g != o || h < k));
            if !redundant && g.iter().any(|x| *x) {
                kept.push(g.clone());
            }
        }
        groups = kept;
    }
    let first = |g: &Vec<bool>| g.iter().position(|x| *x).unwrap_or(n);
    groups.sort_by_key(|g| (first(g), g.iter().rposition(|x| *x).unwrap_or(0)));
    (0..n)
        .map(|k| {
            groups
                .iter()
                .enumerate()
                .filter(|(_, g)| g[k])
                .map(|(l, _)| letter(l))
                .collect()
        })
        .collect()
}

/// The l-th letter: a..z, then A..Z, then a number.
fn letter(l: usize) -> String {
    match l {
        0..26 => char::from(b'a' + l as u8).to_string(),
        26..52 => char::from(b'A' + (l - 26) as u8).to_string(),
        _ => format!("[{l}]"),
    }
}

/// What the survey pages add to a report.
pub(crate) struct SurveyPages {
    /// The section, HTML.
    pub html: String,
    /// (file, caption, SVG).
    pub figures: Vec<(String, String, String)>,
    /// Tables (also CSV and Markdown).
    pub tables: Vec<Table>,
}

/// The survey pages of `study` (whose `[report] baseline` names `baseline`).
pub(crate) fn pages(study: &Study, rows: &[Row], baseline: &str) -> SurveyPages {
    let Some(bx) = study.experiments.iter().position(|e| e.name == baseline) else {
        // The study file's check makes this unreachable for a loaded study.
        return SurveyPages {
            html: String::new(),
            figures: Vec::new(),
            tables: Vec::new(),
        };
    };
    let algos: Vec<&'static AlgorithmInfo> = study.experiments[bx].algorithms.clone();
    // Conditions: the baseline, then every level of every experiment whose noise is on
    // one axis (an experiment that mixes noises has no single profile: left out here).
    let mut conditions = vec![Condition {
        experiment: bx,
        cell: 0,
        axis: None,
        level: 0.0,
    }];
    for (x, e) in study.experiments.iter().enumerate() {
        if x == bx {
            continue;
        }
        let Some(k) = e.survey_axis() else {
            continue;
        };
        for (c, cell) in e.cells.iter().enumerate() {
            conditions.push(Condition {
                experiment: x,
                cell: c,
                axis: Some(k),
                level: cell.values()[k],
            });
        }
    }
    // The rows, by (experiment, cell, algorithm).
    let exp_of: HashMap<&str, usize> = study
        .experiments
        .iter()
        .enumerate()
        .map(|(x, e)| (e.name.as_str(), x))
        .collect();
    let mut by_cell: HashMap<(usize, usize, &str), Vec<&Row>> = HashMap::new();
    for r in rows {
        let Some(&x) = exp_of.get(r.experiment.as_str()) else {
            continue;
        };
        let Some(c) = study.experiments[x]
            .cells
            .iter()
            .position(|c| *c == r.noise)
        else {
            continue;
        };
        by_cell
            .entry((x, c, r.algorithm.as_str()))
            .or_default()
            .push(r);
    }
    let sample = |x: usize, c: usize, a: &AlgorithmInfo| -> Option<Sample> {
        let rows = by_cell.get(&(x, c, a.name))?;
        Some(Sample {
            outcomes: rows
                .iter()
                .map(|r| ((r.env_index, r.trial), r.success))
                .collect(),
            carried: false,
        })
    };
    // samples[condition][algorithm]
    let samples: Vec<Vec<Option<Sample>>> = conditions
        .iter()
        .map(|cond| {
            let e = &study.experiments[cond.experiment];
            algos
                .iter()
                .map(|a| {
                    if e.algorithms.iter().any(|b| b.name == a.name) {
                        return sample(cond.experiment, cond.cell, a);
                    }
                    let named = e.cells[cond.cell].named();
                    (!registry::reads_any(a, &named))
                        .then(|| sample(bx, 0, a))
                        .flatten()
                        .map(|s| Sample { carried: true, ..s })
                })
                .collect()
        })
        .collect();
    let rankings: Vec<Ranking> = samples.iter().map(|s| rank(s)).collect();

    let mut figures = Vec::new();
    let mut tables = Vec::new();
    let mut html = String::from("<h2 id=\"survey\">The survey</h2>\n");
    let _ = writeln!(
        html,
        "<p class=\"note\">{} algorithms under {} conditions: the noise-free experiment <code>{}</code> and every \
         level of every noise experiment. Within a condition, algorithms are ranked by success rate (95 % Wilson \
         intervals); the groups are from {GROUP_TEST} (alpha = {ALPHA}): algorithms that share a letter are not \
         significantly different. An algorithm that cannot sense a condition's noise was not run under it: its \
         noise-free runs are carried over (marked *): under it they would be the same runs with other seeds.</p>",
        algos.len(),
        conditions.len(),
        esc(baseline)
    );

    // The ranking, long form (CSV) and as one matrix per axis (HTML).
    let mut ranking = Table::new(
        "survey_ranking",
        "Survey: ranking per condition, with 95 % Wilson intervals and significance groups",
        &[
            "experiment",
            "axis",
            "level",
            "rank",
            "algorithm",
            "group",
            "episodes",
            "successes",
            "success %",
            "Wilson low %",
            "Wilson high %",
            "noise-free runs carried over",
        ],
    );
    let mut pairs = Table::new(
        "survey_pairs",
        "Survey: every pair in every condition, McNemar's exact test (paired by environment), Holm-corrected per condition",
        &[
            "experiment",
            "axis",
            "level",
            "a",
            "b",
            "only a reached",
            "only b reached",
            "p",
            "p (Holm)",
            "different",
        ],
    );
    for (ci, cond) in conditions.iter().enumerate() {
        let e = &study.experiments[cond.experiment];
        let axis = cond.axis.map_or("none", |k| AXES[k]);
        for (rank, r) in rankings[ci].order.iter().enumerate() {
            let s = samples[ci][r.algorithm].as_ref().expect("ranked");
            let (lo, hi) = wilson(s.successes(), s.n());
            ranking.rows.push(vec![
                e.name.clone(),
                axis.into(),
                format!("{}", cond.level),
                (rank + 1).to_string(),
                algos[r.algorithm].name.into(),
                r.letters.clone(),
                s.n().to_string(),
                s.successes().to_string(),
                fmt(s.rate(), 1),
                fmt(100.0 * lo, 1),
                fmt(100.0 * hi, 1),
                if s.carried { "yes" } else { "no" }.into(),
            ]);
        }
        for &(a, b, only_a, only_b, p, adj) in &rankings[ci].pairs {
            pairs.rows.push(vec![
                e.name.clone(),
                axis.into(),
                format!("{}", cond.level),
                algos[a].name.into(),
                algos[b].name.into(),
                only_a.to_string(),
                only_b.to_string(),
                format!("{p:.3e}"),
                format!("{adj:.3e}"),
                if adj < ALPHA { "1" } else { "0" }.into(),
            ]);
        }
    }
    // Per axis: the baseline column and the axis's levels.
    let mut axes: Vec<(usize, Vec<usize>)> = Vec::new(); // (axis, conditions)
    for (ci, cond) in conditions.iter().enumerate().skip(1) {
        let k = cond.axis.expect("noise conditions have an axis");
        match axes.iter_mut().find(|(a, _)| *a == k) {
            Some((_, list)) => list.push(ci),
            None => axes.push((k, vec![ci])),
        }
    }
    for (_, list) in axes.iter_mut() {
        list.sort_by(|a, b| conditions[*a].level.total_cmp(&conditions[*b].level));
    }
    let base_order: Vec<usize> = rankings[0].order.iter().map(|r| r.algorithm).collect();
    let cell_text = |ci: usize, a: usize| -> String {
        match &samples[ci][a] {
            None => "-".into(),
            Some(s) => {
                let l = rankings[ci].letters_of(a);
                format!("{:.1} {l}{}", s.rate(), if s.carried { "*" } else { "" })
            }
        }
    };
    html.push_str("<h3 id=\"survey-ranking\">Ranking per condition</h3>\n<p>Success % and group letters \
        (per column: the same letter, no significant difference; * noise-free runs carried over). Rows in the \
        order of the noise-free ranking. Every rank, interval and pairwise test: \
        <a href=\"tables/survey_ranking.csv\">survey_ranking.csv</a>, <a href=\"tables/survey_pairs.csv\">survey_pairs.csv</a>.</p>\n");
    // One matrix per axis: level 0 (the baseline) and the axis's levels; without a noise
    // axis, the baseline alone.
    let matrices: Vec<(&str, Vec<(String, usize)>)> = if axes.is_empty() {
        vec![("algorithm", vec![("no noise".to_string(), 0)])]
    } else {
        axes.iter()
            .map(|(k, list)| {
                let columns = std::iter::once(("0".to_string(), 0))
                    .chain(
                        list.iter()
                            .map(|&ci| (format!("{}", conditions[ci].level), ci)),
                    )
                    .collect();
                (AXES[*k], columns)
            })
            .collect()
    };
    for (label, columns) in &matrices {
        let _ = write!(
            html,
            "<table class=\"survey\"><thead><tr><th>{}</th>",
            esc(label)
        );
        for (head, _) in columns {
            let _ = write!(html, "<th>{head}</th>");
        }
        html.push_str("</tr></thead><tbody>");
        for &a in &base_order {
            let _ = write!(
                html,
                "<tr><td style=\"text-align:left\">{}</td>",
                esc(algos[a].name)
            );
            for &(_, ci) in columns {
                let _ = write!(html, "<td>{}</td>", esc(&cell_text(ci, a)));
            }
            html.push_str("</tr>");
        }
        html.push_str("</tbody></table>\n");
    }

    // Robustness profiles: one panel per axis, every algorithm a line from level 0.
    let panels: Vec<LinePanel> = axes
        .iter()
        .map(|(k, list)| {
            let all: Vec<usize> = std::iter::once(0).chain(list.iter().copied()).collect();
            LinePanel {
                title: AXES[*k].replace('_', " "),
                x: all.iter().map(|&ci| conditions[ci].level).collect(),
                series: base_order
                    .iter()
                    .map(|&a| Series {
                        name: algos[a].name.into(),
                        values: all
                            .iter()
                            .map(|&ci| samples[ci][a].as_ref().map(Sample::rate))
                            .collect(),
                        faint: !registry::reads_any(algos[a], &[(AXES[*k], 1.0)]),
                    })
                    .collect(),
            }
        })
        .collect();
    if !panels.is_empty() {
        figures.push((
            "survey_profiles.svg".to_string(),
            "Survey: robustness profiles, success rate against each noise level (level 0 is the noise-free \
             experiment); faint dashed lines are algorithms that cannot sense that noise (their noise-free rate)"
                .to_string(),
            line_panels(
                "Robustness: reached the goal against noise",
                "reached the goal (%)",
                &panels,
            ),
        ));
    }

    // Success against state memory, by sensor.
    let points: Vec<Point> = base_order
        .iter()
        .filter_map(|&a| {
            let s = samples[0][a].as_ref()?;
            let bytes = bugnav_core::algorithms::state_bytes(algos[a].name)?;
            let (lo, hi) = wilson(s.successes(), s.n());
            Some(Point {
                name: algos[a].name.into(),
                x: bytes as f64,
                y: s.rate(),
                lo: 100.0 * lo,
                hi: 100.0 * hi,
                marker: sensor_marker(study, bx, a),
            })
        })
        .collect();
    figures.push((
        "survey_memory.svg".to_string(),
        "Survey: noise-free success rate (95 % Wilson interval) against the controller's state memory \
         (bytes, size_of on the host), by sensor"
            .to_string(),
        scatter(
            "Success against memory and sensor",
            "controller state (bytes)",
            "reached the goal (%), no noise",
            &["wedge (paper's robot)", "omnidirectional ring"],
            &points,
        ),
    ));

    // The family table.
    let mut family = Table::new(
        "survey_family",
        "Survey: the family, what each bug is and how it did",
        &[
            "algorithm",
            "category",
            "sensor",
            "reads",
            "state bytes",
            "leave rule",
            "origin",
            "success % (no noise)",
            "95 % interval",
            "group",
            "median length / A* (successes)",
            "mean success % under noise",
            "worst condition",
        ],
    );
    for &a in &base_order {
        let info = algos[a];
        let Some(s) = samples[0][a].as_ref() else {
            continue;
        };
        let (lo, hi) = wilson(s.successes(), s.n());
        let lengths: Vec<f64> = by_cell
            .get(&(bx, 0, info.name))
            .map(|rs| {
                rs.iter()
                    .filter(|r| r.success && r.normalized_length.is_finite())
                    .map(|r| r.normalized_length)
                    .collect()
            })
            .unwrap_or_default();
        let median = crate::stats::box_stats(&lengths).map(|b| b.median);
        let noisy: Vec<(usize, f64)> = (1..conditions.len())
            .filter_map(|ci| samples[ci][a].as_ref().map(|s| (ci, s.rate())))
            .collect();
        let mean = noisy.iter().map(|(_, r)| r).sum::<f64>() / noisy.len().max(1) as f64;
        let worst = noisy
            .iter()
            .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)));
        let letters = rankings[0].letters_of(a).to_string();
        family.rows.push(vec![
            info.name.into(),
            info.category.into(),
            study.experiments[bx].sensors[a].to_string(),
            NoiseInput::ALL
                .iter()
                .filter(|i| info.senses.contains(i))
                .map(|i| i.describe())
                .collect::<Vec<_>>()
                .join("; "),
            bugnav_core::algorithms::state_bytes(info.name).map_or("-".into(), |b| b.to_string()),
            info.leave.into(),
            info.origin().describe().into(),
            fmt(s.rate(), 1),
            format!("{:.1}-{:.1}", 100.0 * lo, 100.0 * hi),
            letters,
            median.map_or("-".into(), |m| fmt(m, 2)),
            if noisy.is_empty() {
                "-".into()
            } else {
                fmt(mean, 1)
            },
            worst.map_or("-".into(), |(ci, r)| {
                format!("{:.1} % at {}", r, conditions[*ci].label())
            }),
        ]);
    }
    let _ = write!(
        html,
        "<h3 id=\"survey-family\">The family</h3>\n<p>Each bug's category, sensor, the inputs it reads, its \
         state (bytes), its leave rule, whether it is as published, adapted to this robot or has rules \
         reconstructed, and how it did (<a href=\"tables/survey_family.csv\">survey_family.csv</a>).</p>\n{}\n",
        family.html()
    );

    // The conclusions in words.
    let said = conclusions(&conditions, &samples, &rankings, &algos, &axes);
    html.push_str("<h3 id=\"survey-conclusions\">What the survey shows</h3>\n<ul>\n");
    for line in &said {
        let _ = writeln!(html, "<li>{}</li>", esc(line));
    }
    html.push_str("</ul>\n");
    let mut words = Table::new(
        "survey_conclusions",
        "Survey: the conclusions, in words, each with its test",
        &["conclusion"],
    );
    words.rows = said.into_iter().map(|l| vec![l]).collect();

    tables.extend([ranking, pairs, family, words]);
    SurveyPages {
        html,
        figures,
        tables,
    }
}

/// The scatter's marker of an algorithm of the baseline: 0 on the wedge, 1 on a ring.
fn sensor_marker(study: &Study, bx: usize, a: usize) -> usize {
    usize::from(study.experiments[bx].sensors[a] != SensorConfig::Wedge)
}

/// A condition's ranking and groups.
fn rank(samples: &[Option<Sample>]) -> Ranking {
    let mut present: Vec<usize> = (0..samples.len())
        .filter(|&a| samples[a].is_some())
        .collect();
    let rate = |a: usize| samples[a].as_ref().map_or(0.0, Sample::rate);
    present.sort_by(|x, y| rate(*y).total_cmp(&rate(*x)).then(x.cmp(y)));
    let mut raw = Vec::new();
    for i in 0..present.len() {
        for j in i + 1..present.len() {
            let (a, b) = (present[i], present[j]);
            let (sa, sb) = (samples[a].as_ref().unwrap(), samples[b].as_ref().unwrap());
            let (only_a, only_b) = discordant(sa, sb);
            raw.push((i, j, a, b, only_a, only_b, mcnemar_exact(only_a, only_b)));
        }
    }
    let adjusted = holm(&raw.iter().map(|r| r.6).collect::<Vec<_>>());
    let different: Vec<(usize, usize)> = raw
        .iter()
        .zip(&adjusted)
        .filter(|(_, adj)| **adj < ALPHA)
        .map(|(r, _)| (r.0, r.1))
        .collect();
    let groups = letters(present.len(), &different);
    Ranking {
        order: present
            .iter()
            .zip(groups)
            .map(|(&algorithm, letters)| Ranked { algorithm, letters })
            .collect(),
        pairs: raw
            .iter()
            .zip(&adjusted)
            .map(|(r, adj)| (r.2, r.3, r.4, r.5, r.6, *adj))
            .collect(),
    }
}

/// The survey's findings as sentences, each naming the test it rests on.
fn conclusions(
    conditions: &[Condition],
    samples: &[Vec<Option<Sample>>],
    rankings: &[Ranking],
    algos: &[&'static AlgorithmInfo],
    axes: &[(usize, Vec<usize>)],
) -> Vec<String> {
    let name = |a: usize| algos[a].name;
    let rate = |ci: usize, a: usize| samples[ci][a].as_ref().map_or(f64::NAN, Sample::rate);
    let carried = |ci: usize, a: usize| samples[ci][a].as_ref().is_some_and(|s| s.carried);
    let list = |names: &[String]| match names.len() {
        0 => String::new(),
        1 => names[0].clone(),
        n => format!("{} and {}", names[..n - 1].join(", "), names[n - 1]),
    };
    let mut out = Vec::new();
    // Per condition: the best, those not significantly different from it, and the
    // weakest evidence that it beats the rest.
    for (ci, cond) in conditions.iter().enumerate() {
        let r = &rankings[ci];
        let Some(top) = r.order.first().map(|t| t.algorithm) else {
            continue;
        };
        let with_top: Vec<&(usize, usize, u64, u64, f64, f64)> = r
            .pairs
            .iter()
            .filter(|p| p.0 == top || p.1 == top)
            .collect();
        let other = |p: &(usize, usize, u64, u64, f64, f64)| if p.0 == top { p.1 } else { p.0 };
        let level: Vec<String> = r
            .order
            .iter()
            .skip(1)
            .filter(|x| {
                with_top
                    .iter()
                    .any(|p| other(p) == x.algorithm && p.5 >= ALPHA)
            })
            .map(|x| format!("{} ({:.1} %)", name(x.algorithm), rate(ci, x.algorithm)))
            .collect();
        let beaten: Vec<f64> = with_top
            .iter()
            .filter(|p| p.5 < ALPHA)
            .map(|p| p.5)
            .collect();
        let where_ = match cond.axis {
            None => "Without noise".to_string(),
            Some(k) => format!("Under {} = {}", AXES[k].replace('_', " "), cond.level),
        };
        let mut sentence = format!(
            "{where_}, {} is best ({:.1} %{})",
            name(top),
            rate(ci, top),
            if carried(ci, top) {
                ", its noise-free runs: it cannot sense this noise"
            } else {
                ""
            }
        );
        if !level.is_empty() {
            let _ = write!(
                sentence,
                "; {} {} not significantly different from it",
                list(&level),
                if level.len() == 1 { "is" } else { "are" }
            );
        }
        match beaten.len() {
            0 if r.order.len() > 1 => {
                let _ = write!(sentence, "; it beats none of the others significantly");
            }
            0 => {}
            n => {
                let _ = write!(
                    sentence,
                    "; it beats the other {n} significantly (largest Holm-adjusted p {:.2e})",
                    beaten.iter().fold(0.0_f64, |m, p| m.max(*p))
                );
            }
        }
        out.push(format!("{sentence} ({GROUP_TEST})."));
    }
    // Per axis, at its highest level: who does best of those that sense the noise, and
    // who loses most; each change tested against the same algorithm's noise-free runs on
    // the same environments.
    let change = |ci: usize, a: usize| -> f64 {
        match (samples[0][a].as_ref(), samples[ci][a].as_ref()) {
            (Some(base), Some(noisy)) => {
                let (lost, gained) = discordant(base, noisy);
                mcnemar_exact(lost, gained)
            }
            _ => f64::NAN,
        }
    };
    for (k, list_ci) in axes {
        // The lists are sorted by level.
        let Some(&last) = list_ci.last() else {
            continue;
        };
        let sensing: Vec<usize> = (0..algos.len())
            .filter(|&a| registry::reads_any(algos[a], &[(AXES[*k], 1.0)]))
            .filter(|&a| samples[0][a].is_some() && samples[last][a].is_some())
            .collect();
        let drop = |a: usize| rate(0, a) - rate(last, a);
        let best = sensing
            .iter()
            .copied()
            .max_by(|x, y| rate(last, *x).total_cmp(&rate(last, *y)).then(y.cmp(x)));
        let worst = sensing
            .iter()
            .copied()
            .max_by(|x, y| drop(*x).total_cmp(&drop(*y)).then(y.cmp(x)));
        let (Some(b), Some(w)) = (best, worst) else {
            continue;
        };
        let axis = AXES[*k].replace('_', " ");
        let head = format!(
            "At the highest {axis} ({}), of the {} algorithms that sense it {} succeeds most often ({:.1} %, against {:.1} % without noise; change p = {:.2e})",
            conditions[last].level,
            sensing.len(),
            name(b),
            rate(last, b),
            rate(0, b),
            change(last, b)
        );
        let tail = if drop(w) > 0.0 {
            format!(
                " and {} loses most ({:.1} % to {:.1} %; change p = {:.2e})",
                name(w),
                rate(0, w),
                rate(last, w),
                change(last, w)
            )
        } else {
            " and none of them succeeds less often than without noise".to_string()
        };
        out.push(format!(
            "{head}{tail} (each change: McNemar's exact test against the same algorithm's noise-free runs on the same environments, not corrected)."
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mcnemar_matches_the_binomial_tail() {
        // 2 * P(X <= 2) for X ~ Bin(10, 1/2) = 2 * 56 / 1024.
        assert!((mcnemar_exact(2, 8) - 112.0 / 1024.0).abs() < 1e-12);
        assert_eq!(mcnemar_exact(8, 2), mcnemar_exact(2, 8));
        // Large counts do not underflow to nonsense.
        let p = mcnemar_exact(400, 600);
        assert!(p > 0.0 && p < 1e-9, "{p}");
        assert!((mcnemar_exact(1000, 1000) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn holm_is_monotone_and_capped() {
        let adj = holm(&[0.5, 0.001, 0.02, 0.04]);
        assert_eq!(adj[1], 0.004);
        assert!((adj[2] - 0.06).abs() < 1e-12);
        assert!((adj[3] - 0.08).abs() < 1e-12);
        assert_eq!(adj[0], 0.5_f64.max(0.08));
        assert_eq!(holm(&[0.9, 0.9]), vec![1.0, 1.0]);
    }

    #[test]
    fn letters_share_only_where_no_difference() {
        // Nothing different: one group.
        assert_eq!(letters(3, &[]), vec!["a", "a", "a"]);
        // Everything different: one letter each.
        assert_eq!(letters(3, &[(0, 1), (0, 2), (1, 2)]), vec!["a", "b", "c"]);
        // A chain: 0~1, 1~2, but 0 != 2.
        assert_eq!(letters(3, &[(0, 2)]), vec!["a", "ab", "b"]);
        // Every pair not in `different` shares a letter, every pair in it does not.
        let diff = [(0, 3), (1, 3), (0, 4), (2, 4)];
        let l = letters(5, &diff);
        for i in 0..5 {
            for j in i + 1..5 {
                let share = l[i].chars().any(|c| l[j].contains(c));
                assert_eq!(share, !diff.contains(&(i, j)), "{i} {j}: {l:?}");
            }
        }
    }
}
