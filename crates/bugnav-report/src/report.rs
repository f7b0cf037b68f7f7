//! `bugnav report DIR`: the statistics of a results folder as a self-contained HTML page
//! (`DIR/report/index.html`: inline SVG and CSS, no network) with every figure also as
//! an SVG file and every table also as CSV and Markdown.

#![allow(clippy::needless_range_loop)] // cells are indexed in step across several parallel lists

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use bugnav_core::rng::mix64;
use bugnav_study::folder::FolderLock;
use bugnav_study::output::read_rows;
use bugnav_study::row::Row;
use bugnav_study::runner::results_study;
use bugnav_study::study::{AXES, Experiment, Study};
use serde::Deserialize;
use thiserror::Error;

use crate::charts::{Bar, bar_chart, box_chart};
use crate::stats::{
    ALPHA, BoxStats, Count, bootstrap_mean_tests, box_stats, logistic, ols, two_proportion, wilson,
};

/// One pairwise bootstrap test of the report: the first columns of its row, the two
/// samples, and the seed of its stream.
type BootstrapJob = (Vec<String>, Vec<f64>, Vec<f64>, u64);

/// Why there is no report.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct ReportError(pub String);

/// How to make the report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReportOptions {
    /// Bootstrap resamples per test.
    pub resamples: u32,
    /// Re-run a few episodes to draw trajectory figures.
    pub trajectories: bool,
    /// The environment of the trajectory figures (`--env`; `None`: the study's
    /// `[report] env`, else 0).
    pub env: Option<usize>,
    /// Also write every figure as PDF (`--format svg,pdf`), for papers.
    pub pdf: bool,
    /// Threads for the bootstrap tests (`--jobs`; `None`: one a core). The results do
    /// not depend on it: each test has a stream of its own.
    pub jobs: Option<usize>,
}

impl ReportOptions {
    /// The threads to use: [`ReportOptions::jobs`], else one a core.
    fn threads(&self) -> usize {
        self.jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    }
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            resamples: crate::stats::BOOTSTRAP_RESAMPLES,
            trajectories: true,
            env: None,
            pdf: false,
            jobs: None,
        }
    }
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportSummary {
    /// The page.
    pub index: PathBuf,
    /// Figures drawn.
    pub figures: usize,
    /// Tables written.
    pub tables: usize,
    /// The "paper vs bugnav" table as Markdown (empty if no row matched the paper).
    pub paper_table: String,
}

/// A table, written as CSV, Markdown and HTML.
pub(crate) struct Table {
    pub(crate) name: &'static str,
    pub(crate) title: String,
    pub(crate) header: Vec<String>,
    pub(crate) rows: Vec<Vec<String>>,
}

impl Table {
    pub(crate) fn new(name: &'static str, title: &str, header: &[&str]) -> Table {
        Table {
            name,
            title: title.into(),
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }
    fn csv(&self) -> String {
        let q = |f: &String| {
            if f.contains([',', '"']) {
                format!("\"{}\"", f.replace('"', "\"\""))
            } else {
                f.clone()
            }
        };
        let mut s = self.header.iter().map(q).collect::<Vec<_>>().join(",") + "\n";
        for r in &self.rows {
            s += &(r.iter().map(q).collect::<Vec<_>>().join(",") + "\n");
        }
        s
    }
    fn markdown(&self) -> String {
        let mut s = format!(
            "| {} |\n|{}|\n",
            self.header.join(" | "),
            vec!["---"; self.header.len()].join("|")
        );
        for r in &self.rows {
            s += &format!("| {} |\n", r.join(" | "));
        }
        s
    }
    pub(crate) fn html(&self) -> String {
        let e = crate::charts::esc;
        let mut s = String::from("<table><thead><tr>");
        for h in &self.header {
            let _ = write!(s, "<th>{}</th>", e(h));
        }
        s.push_str("</tr></thead><tbody>");
        for r in &self.rows {
            s.push_str("<tr>");
            for c in r {
                let _ = write!(s, "<td>{}</td>", e(c));
            }
            s.push_str("</tr>");
        }
        s + "</tbody></table>"
    }
}

/// The published numbers, extracted from the paper's figure data
/// (`data/paper_figures.toml`, made by `data/extract_paper_figures.py`).
#[derive(Debug, Deserialize)]
struct PaperData {
    #[serde(default)]
    success: Vec<PaperSuccess>,
    #[serde(default)]
    length: Vec<PaperLength>,
    #[serde(default)]
    regression: Vec<PaperRegression>,
}

#[derive(Debug, Deserialize)]
struct PaperRegression {
    table: String,
    experiment: String,
    algorithm: String,
    kind: String,
    slope: f64,
    intercept: f64,
    r2: f64,
}

/// The x the paper's appendix C regressed on, per unit of bugnav's level (found by the
/// extraction: false positives on 0, 0.2, ..., 1.0 for 0 ... 0.0025 per tick, false
/// negatives on p / 10; the others in bugnav's units).
fn paper_x_per_level(experiment: &str) -> f64 {
    match experiment {
        "false_positive" => 400.0,
        "false_negative" => 0.1,
        _ => 1.0,
    }
}

#[derive(Debug, Deserialize)]
struct PaperSuccess {
    figure: String,
    experiment: String,
    algorithm: String,
    level: f64,
    success_percent: f64,
}

#[derive(Debug, Deserialize)]
struct PaperLength {
    figure: String,
    experiment: String,
    algorithm: String,
    level: f64,
    median: Option<f64>,
}

const PAPER_DATA: &str = include_str!("../data/paper_figures.toml");

/// The axis an experiment sweeps (the first whose level changes), if any.
pub(crate) fn sweep_axis(e: &Experiment) -> Option<usize> {
    (0..AXES.len()).find(|&k| {
        e.cells
            .iter()
            .any(|c| c.values()[k] != e.cells[0].values()[k])
    })
}

fn level_label(e: &Experiment, cell: usize) -> String {
    match sweep_axis(e) {
        Some(k) => format!("{}", e.cells[cell].values()[k]),
        None => "none".into(),
    }
}

pub(crate) fn fmt(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "-".into()
    }
}

/// The rows of each (experiment, algorithm), by name, each in the rows' order: gathered
/// once, so that selecting a cell's rows looks at that pair's rows alone, not at every
/// row again (a survey's 401 000 rows, once for each of hundreds of cells, took most of
/// its report's time).
struct Groups<'a>(HashMap<&'a str, HashMap<&'a str, Vec<&'a Row>>>);

impl<'a> Groups<'a> {
    fn of(rows: &'a [Row]) -> Self {
        let mut groups: HashMap<&str, HashMap<&str, Vec<&Row>>> = HashMap::new();
        for r in rows {
            groups
                .entry(r.experiment.as_str())
                .or_default()
                .entry(r.algorithm.as_str())
                .or_default()
                .push(r);
        }
        Groups(groups)
    }

    /// The rows of experiment `e` (by name) and `algorithm`, in order.
    fn of_algorithm(&self, e: &Experiment, algorithm: &str) -> &[&'a Row] {
        self.0
            .get(e.name.as_str())
            .and_then(|by_algorithm| by_algorithm.get(algorithm))
            .map_or(&[], |v| v.as_slice())
    }
}

/// The rows of one (experiment, cell, algorithm), in order.
fn select<'a>(groups: &Groups<'a>, e: &Experiment, cell: usize, algorithm: &str) -> Vec<&'a Row> {
    groups
        .of_algorithm(e, algorithm)
        .iter()
        .copied()
        .filter(|r| r.noise == e.cells[cell])
        .collect()
}

fn load(dir: &Path) -> Result<(Study, Vec<Row>), ReportError> {
    let err = |m: String| ReportError(format!("{}: {m}", dir.display()));
    if !dir.is_dir() {
        return Err(err("no such results folder".into()));
    }
    let (study, provenance) = results_study(dir).map_err(ReportError)?;
    let version = provenance
        .as_ref()
        .map(|p| p.bugnav_version.clone())
        .unwrap_or_default();
    let ours = env!("CARGO_PKG_VERSION");
    let minor = |v: &str| v.split('.').take(2).collect::<Vec<_>>().join(".");
    if version.is_empty() || minor(&version) != minor(ours) {
        return Err(err(format!(
            "written by bugnav {}, this is bugnav {ours}: incompatible results; run the sweep again with this version",
            if version.is_empty() {
                "of an unknown version".to_string()
            } else {
                version
            }
        )));
    }
    let csv = dir.join("runs.csv");
    if !csv.exists() {
        let why = if dir.join("runs.csv.part").exists() {
            "the sweep has not finished (runs.csv.part); run the same command again to resume it"
        } else {
            "no runs.csv"
        };
        return Err(err(why.into()));
    }
    let (rows, dropped) = read_rows(&csv).map_err(|e| ReportError(e.to_string()))?;
    if dropped {
        return Err(err("runs.csv has unreadable rows".into()));
    }
    if rows.is_empty() {
        return Err(err("runs.csv holds no episodes".into()));
    }
    if let Some(p) = &provenance
        && p.written != rows.len() as u64
    {
        return Err(err(format!(
            "runs.csv holds {} rows, provenance.json says {}: the sweep was interrupted while finishing; run the same command again",
            rows.len(),
            p.written
        )));
    }
    Ok((study, rows))
}

/// Writes `DIR/report/`.
pub fn write_report(dir: &Path, opts: &ReportOptions) -> Result<ReportSummary, ReportError> {
    if dir.is_dir() {
        // One writer per results folder: not while a sweep or another report writes it.
        let _lock = FolderLock::acquire(dir, "DIR").map_err(ReportError)?;
        return write_report_locked(dir, opts);
    }
    write_report_locked(dir, opts)
}

fn write_report_locked(dir: &Path, opts: &ReportOptions) -> Result<ReportSummary, ReportError> {
    let (study, rows) = load(dir)?;
    let env = crate::trajectories::environment(&study, opts.env)?;
    let (study, rows) = (&study, &rows[..]);
    // The trajectory figures re-run episodes: with threads to spare, they run beside
    // the statistics instead of after them.
    let trajectories = || crate::trajectories::figures(study, env);
    if !opts.trajectories || opts.threads() < 2 {
        return write_report_with(dir, opts, study, rows, || {
            if opts.trajectories {
                trajectories()
            } else {
                Vec::new()
            }
        });
    }
    std::thread::scope(|scope| {
        let drawn = scope.spawn(trajectories);
        write_report_with(dir, opts, study, rows, || {
            drawn
                .join()
                .expect("drawing a trajectory figure does not panic")
        })
    })
}

/// [`write_report`] of the loaded `study` and its `rows`, whose trajectory figures
/// `trajectories` gives.
fn write_report_with(
    dir: &Path,
    opts: &ReportOptions,
    study: &Study,
    rows: &[Row],
    trajectories: impl FnOnce() -> Vec<(String, String, String)>,
) -> Result<ReportSummary, ReportError> {
    let is_paper = crate::paper::is_paper_study(study);
    let by_pair = Groups::of(rows);
    let out = dir.join("report");
    let io = |p: &Path, e: std::io::Error| ReportError(format!("{}: {e}", p.display()));
    for d in [out.clone(), out.join("figures"), out.join("tables")] {
        std::fs::create_dir_all(&d).map_err(|e| io(&d, e))?;
    }
    let mut figures: Vec<(String, String, String)> = Vec::new(); // (file, caption, svg)
    let mut sections = String::new();
    let mut tables: Vec<Table> = Vec::new();

    let mut success = Table::new(
        "success",
        "Success rate per experiment, noise level and algorithm, with 95 % Wilson intervals",
        &[
            "experiment",
            "axis",
            "level",
            "algorithm",
            "episodes",
            "successes",
            "success %",
            "Wilson low %",
            "Wilson high %",
            "map sets",
            "set min %",
            "set max %",
            "ignored noise",
            "unreachable",
        ],
    );
    let mut lengths = Table::new(
        "lengths",
        "Trajectory length / A* (box-plot statistics, Tukey hinges; all runs, failures included, as in the paper; and successes only)",
        &[
            "experiment",
            "level",
            "algorithm",
            "runs",
            "n",
            "median",
            "q1",
            "q3",
            "lower whisker",
            "upper whisker",
            "mean",
            "outliers",
        ],
    );
    let mut boot = Table::new(
        "bootstrap",
        "Pairwise two-sample bootstrap tests (difference of means, pooled resampling, two-sided)",
        &[
            "experiment",
            "level",
            "metric",
            "a",
            "b",
            "mean a - mean b",
            "p",
            "different (p < alpha)",
        ],
    );
    let mut reg = Table::new(
        "regressions",
        "Regressions against the noise axis",
        &[
            "experiment",
            "axis",
            "algorithm",
            "model",
            "slope",
            "intercept",
            "R^2 (logistic: McFadden)",
        ],
    );
    // A study of many algorithms may leave the pairwise bootstrap out ([report]
    // bootstrap = false): its tests grow with the square of the algorithms.
    let bootstrap = study.file.report.as_ref().is_none_or(|r| r.bootstrap);
    for (x, e) in study.experiments.iter().enumerate() {
        let axis = sweep_axis(e);
        let axis_name = axis.map_or("none", |k| AXES[k]);
        let groups: Vec<String> = (0..e.cells.len()).map(|c| level_label(e, c)).collect();
        let names: Vec<&str> = e.algorithms.iter().map(|a| a.name).collect();
        let mut bar_series = Vec::new();
        let (mut box_all, mut box_ok) = (Vec::new(), Vec::new());
        for (ai, a) in names.iter().enumerate() {
            let mut bars = Vec::new();
            let (mut all, mut ok) = (Vec::new(), Vec::new());
            for c in 0..e.cells.len() {
                let sel = select(&by_pair, e, c, a);
                if sel.is_empty() {
                    bars.push(None);
                    all.push(None);
                    ok.push(None);
                    continue;
                }
                let k = sel.iter().filter(|r| r.success).count() as u64;
                let n = sel.len() as u64;
                let (lo, hi) = wilson(k, n);
                let rate = 100.0 * k as f64 / n as f64;
                let (sets, set_lo, set_hi) = set_spread(e, &sel);
                success.rows.push(vec![
                    e.name.clone(),
                    axis_name.into(),
                    groups[c].clone(),
                    a.to_string(),
                    n.to_string(),
                    k.to_string(),
                    fmt(rate, 1),
                    fmt(100.0 * lo, 1),
                    fmt(100.0 * hi, 1),
                    sets.to_string(),
                    fmt(set_lo, 1),
                    fmt(set_hi, 1),
                    // A level the algorithm does not read: the cell repeats the noise-free one.
                    bugnav_sim::registry::ignored_noise(e.algorithms[ai], &e.cells[c].named())
                        .join("+"),
                    // Runs the algorithm ended itself, judging the target unreachable
                    // (never right in a generated map: its start and target are connected).
                    sel.iter()
                        .filter(|r| r.outcome == "unreachable")
                        .count()
                        .to_string(),
                ]);
                bars.push(Some(Bar {
                    value: rate,
                    lo: 100.0 * lo,
                    hi: 100.0 * hi,
                    sets: (sets > 1).then_some((set_lo, set_hi)),
                }));
                let v_all: Vec<f64> = sel.iter().map(|r| r.normalized_length).collect();
                let v_ok: Vec<f64> = sel
                    .iter()
                    .filter(|r| r.success)
                    .map(|r| r.normalized_length)
                    .collect();
                for (subset, v, dst) in [("all", &v_all, &mut all), ("successes", &v_ok, &mut ok)] {
                    let b = box_stats(v);
                    if let Some(b) = &b {
                        lengths.rows.push(vec![
                            e.name.clone(),
                            groups[c].clone(),
                            a.to_string(),
                            subset.into(),
                            b.n.to_string(),
                            fmt(b.median, 3),
                            fmt(b.q1, 3),
                            fmt(b.q3, 3),
                            fmt(b.lower_whisker, 3),
                            fmt(b.upper_whisker, 3),
                            fmt(b.mean, 3),
                            b.outliers.len().to_string(),
                        ]);
                    }
                    dst.push(b);
                }
            }
            bar_series.push((*a, bars));
            box_all.push((*a, all));
            box_ok.push((*a, ok));
            // Regressions against the axis.
            if let Some(k) = axis {
                let sel = by_pair.of_algorithm(e, a);
                let xs: Vec<f64> = sel.iter().map(|r| r.noise.values()[k]).collect();
                let finite: Vec<(f64, f64)> = sel
                    .iter()
                    .zip(&xs)
                    .filter(|(r, _)| r.normalized_length.is_finite())
                    .map(|(r, x)| (*x, r.normalized_length))
                    .collect();
                let (fx, fy): (Vec<f64>, Vec<f64>) = finite.into_iter().unzip();
                let push = |reg: &mut Table, model: &str, l: Option<crate::stats::Line>| {
                    reg.rows.push(match l {
                        Some(l) => vec![
                            e.name.clone(),
                            AXES[k].into(),
                            a.to_string(),
                            model.into(),
                            fmt(l.slope, 4),
                            fmt(l.intercept, 4),
                            fmt(l.r2, 4),
                        ],
                        None => vec![
                            e.name.clone(),
                            AXES[k].into(),
                            a.to_string(),
                            model.into(),
                            "-".into(),
                            "-".into(),
                            "-".into(),
                        ],
                    });
                };
                push(&mut reg, "OLS of length / A*", ols(&fx, &fy));
                let ys: Vec<bool> = sel.iter().map(|r| r.success).collect();
                push(
                    &mut reg,
                    "logistic (MLE) of success",
                    logistic(&xs, &ys).map(|l| l.line),
                );
                let (lx, ly): (Vec<f64>, Vec<f64>) = (0..e.cells.len())
                    .filter_map(|c| {
                        let s = select(&by_pair, e, c, a);
                        (!s.is_empty()).then(|| {
                            (
                                e.cells[c].values()[k],
                                s.iter().filter(|r| r.success).count() as f64 / s.len() as f64,
                            )
                        })
                    })
                    .unzip();
                push(
                    &mut reg,
                    "OLS line through success rates (the paper's appendix C)",
                    ols(&lx, &ly),
                );
            }
        }
        // Pairwise bootstrap tests within each cell: the first columns of each row, the
        // two samples and the test's seed.
        let mut tests: Vec<BootstrapJob> = Vec::new();
        for c in (0..e.cells.len()).filter(|_| bootstrap) {
            for i in 0..names.len() {
                for j in i + 1..names.len() {
                    let (sa, sb) = (
                        select(&by_pair, e, c, names[i]),
                        select(&by_pair, e, c, names[j]),
                    );
                    if sa.is_empty() || sb.is_empty() {
                        continue;
                    }
                    let seed = mix64(mix64(mix64(x as u64) ^ c as u64) ^ ((i * 16 + j) as u64));
                    let metrics: [(&str, Vec<f64>, Vec<f64>); 2] = [
                        (
                            "length / A*",
                            sa.iter()
                                .map(|r| r.normalized_length)
                                .filter(|v| v.is_finite())
                                .collect(),
                            sb.iter()
                                .map(|r| r.normalized_length)
                                .filter(|v| v.is_finite())
                                .collect(),
                        ),
                        (
                            "success",
                            sa.iter().map(|r| f64::from(u8::from(r.success))).collect(),
                            sb.iter().map(|r| f64::from(u8::from(r.success))).collect(),
                        ),
                    ];
                    for (m, (metric, va, vb)) in metrics.into_iter().enumerate() {
                        let row = vec![
                            e.name.clone(),
                            groups[c].clone(),
                            metric.into(),
                            names[i].into(),
                            names[j].into(),
                        ];
                        tests.push((row, va, vb, mix64(seed ^ m as u64)));
                    }
                }
            }
        }
        // Each test has a stream of its own, so they run on every core and give the
        // same p-values in the same rows as one after the other.
        let jobs: Vec<(&[f64], &[f64], u64)> = tests
            .iter()
            .map(|(_, va, vb, seed)| (va.as_slice(), vb.as_slice(), *seed))
            .collect();
        let results = bootstrap_mean_tests(&jobs, opts.resamples, opts.threads());
        for ((mut row, ..), (d, p)) in tests.into_iter().zip(results) {
            row.extend([
                fmt(d, 4),
                fmt(p, 4),
                if p < ALPHA { "1" } else { "0" }.into(),
            ]);
            boot.rows.push(row);
        }
        let x_label = if axis.is_some() {
            axis_name.replace('_', " ")
        } else {
            String::new()
        };
        let slug = e.name.replace(|c: char| !c.is_ascii_alphanumeric(), "_");
        figures.push((
            format!("{slug}_success.svg"),
            format!(
                "{}: success rate per algorithm{}{}",
                e.name,
                if study.file.map_sets > 1 {
                    format!(
                        ", pooled over {} map sets (grey ticks: the lowest and highest set)",
                        study.file.map_sets
                    )
                } else {
                    String::new()
                },
                cite(is_paper, &e.name, crate::paper::Kind::Success)
            ),
            bar_chart(
                &format!("{}: reached the goal", e.name),
                &x_label,
                &groups,
                &bar_series,
            ),
        ));
        figures.push((
            format!("{slug}_length_all.svg"),
            format!(
                "{}: trajectory length / A*, all runs (failures included, as in the paper){}",
                e.name,
                cite(is_paper, &e.name, crate::paper::Kind::Length)
            ),
            box_chart(
                &format!("{}: length / A*, all runs", e.name),
                &x_label,
                &groups,
                &box_all,
                10.0,
            ),
        ));
        figures.push((
            format!("{slug}_length_successes.svg"),
            format!("{}: trajectory length / A*, successful runs only", e.name),
            box_chart(
                &format!("{}: length / A*, successes only", e.name),
                &x_label,
                &groups,
                &box_ok,
                10.0,
            ),
        ));
    }

    // Trajectory figures: re-run episodes of the chosen environment (trajectories.rs).
    figures.extend(trajectories());

    // Paper vs bugnav.
    let paper: PaperData = toml::from_str(PAPER_DATA)
        .map_err(|e| ReportError(format!("data/paper_figures.toml: {e}")))?;
    let mut versus = Table::new(
        "paper_vs_bugnav",
        "The paper's published numbers beside this run's",
        &[
            "figure",
            "experiment",
            "level",
            "algorithm",
            "paper success %",
            "bugnav success %",
            "difference (pp)",
            "bugnav 95 % interval",
            "bugnav set range",
            "p (paper vs bugnav)",
            "paper inside",
            "paper median",
            "bugnav median",
        ],
    );
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs());
    for p in &paper.success {
        let Some(e) = study.experiments.iter().find(|e| e.name == p.experiment) else {
            continue;
        };
        let axis = sweep_axis(e);
        let Some(c) = (0..e.cells.len()).find(|&c| {
            axis.map_or(near(p.level, 0.0), |k| {
                near(e.cells[c].values()[k], p.level)
            })
        }) else {
            continue;
        };
        let sel = select(&by_pair, e, c, &p.algorithm);
        if sel.is_empty() {
            continue;
        }
        let k = sel.iter().filter(|r| r.success).count() as u64;
        let (lo, hi) = wilson(k, sel.len() as u64);
        let rate = 100.0 * k as f64 / sel.len() as f64;
        let inside = (100.0 * lo..=100.0 * hi).contains(&p.success_percent);
        let paper_median = paper
            .length
            .iter()
            .find(|l| {
                l.experiment == p.experiment && l.algorithm == p.algorithm && near(l.level, p.level)
            })
            .and_then(|l| l.median.map(|m| (m, l.figure.clone())));
        let ours_median = box_stats(&sel.iter().map(|r| r.normalized_length).collect::<Vec<_>>())
            .map(|b: BoxStats| b.median);
        versus.rows.push(vec![
            match &paper_median {
                Some((_, f)) if *f != p.figure => format!("{} / {f}", p.figure),
                _ => p.figure.clone(),
            },
            p.experiment.clone(),
            level_label(e, c),
            p.algorithm.clone(),
            fmt(p.success_percent, 1),
            fmt(rate, 1),
            fmt(rate - p.success_percent, 1),
            format!("{:.1}-{:.1}", 100.0 * lo, 100.0 * hi),
            {
                let (_, set_lo, set_hi) = set_spread(e, &sel);
                format!("{set_lo:.1}-{set_hi:.1}")
            },
            {
                // The paper's rate is itself a sample, of one map set: compare it with the
                // pooled rate by a two-sided two-proportion test, the paper's count taken
                // as the size of one of this run's map sets.
                let n_paper = (e.environments.per_set() as u64 * e.trials as u64).max(1);
                let paper_count = Count {
                    successes: (p.success_percent / 100.0 * n_paper as f64).round() as u64,
                    n: n_paper,
                };
                let t = two_proportion(
                    Count {
                        successes: k,
                        n: sel.len() as u64,
                    },
                    paper_count,
                );
                let p2 = (2.0 * t.p_below.min(t.p_above())).min(1.0);
                if p2.is_nan() {
                    "-".into()
                } else {
                    format!("{p2:.2e}")
                }
            },
            if inside { "yes" } else { "no" }.into(),
            paper_median.map_or("-".into(), |(m, _)| fmt(m, 2)),
            ours_median.map_or("-".into(), |m| fmt(m, 2)),
        ]);
    }
    let paper_table = if versus.rows.is_empty() {
        String::new()
    } else {
        versus.markdown()
    };
    // The paper's appendix C regressions beside the same regressions of this run, on the
    // paper's x scale: "linear" is OLS of length / A* on the level; the paper's
    // "logistic" rows are reproduced by an OLS line through the success rates
    // (docs/as-run.md section 9), so that is what they are compared with.
    let mut versus_reg = Table::new(
        "paper_vs_bugnav_regressions",
        "The paper's appendix C regressions beside this run's (on the paper's x scale)",
        &[
            "table",
            "experiment",
            "algorithm",
            "paper model",
            "compared with",
            "paper slope",
            "bugnav slope",
            "paper intercept",
            "bugnav intercept",
            "paper R^2",
            "bugnav R^2",
        ],
    );
    for p in &paper.regression {
        let Some(e) = study.experiments.iter().find(|e| e.name == p.experiment) else {
            continue;
        };
        let Some(k) = sweep_axis(e) else { continue };
        let sel = by_pair.of_algorithm(e, &p.algorithm);
        if sel.is_empty() {
            continue;
        }
        let scale = paper_x_per_level(&p.experiment);
        let (ours, compared) = if p.kind == "linear" {
            let (x, y): (Vec<f64>, Vec<f64>) = sel
                .iter()
                .filter(|r| r.normalized_length.is_finite())
                .map(|r| (r.noise.values()[k] * scale, r.normalized_length))
                .unzip();
            (ols(&x, &y), "OLS of length / A*")
        } else {
            let (x, y): (Vec<f64>, Vec<f64>) = (0..e.cells.len())
                .filter_map(|c| {
                    let s = select(&by_pair, e, c, &p.algorithm);
                    (!s.is_empty()).then(|| {
                        (
                            e.cells[c].values()[k] * scale,
                            s.iter().filter(|r| r.success).count() as f64 / s.len() as f64,
                        )
                    })
                })
                .unzip();
            (ols(&x, &y), "OLS line through the success rates")
        };
        let o =
            |f: fn(&crate::stats::Line) -> f64| ours.as_ref().map_or("-".into(), |l| fmt(f(l), 3));
        versus_reg.rows.push(vec![
            p.table.clone(),
            p.experiment.clone(),
            p.algorithm.clone(),
            p.kind.clone(),
            compared.into(),
            fmt(p.slope, 3),
            o(|l| l.slope),
            fmt(p.intercept, 3),
            o(|l| l.intercept),
            fmt(p.r2, 3),
            o(|l| l.r2),
        ]);
    }
    // The paper's conclusions, tested (first among the tables, and a section of its own).
    let claims = crate::conclusions::test_claims(study, rows, opts.resamples);
    let mut conclusions = Table::new(
        "conclusions",
        "The paper's conclusions, tested on this run's data",
        &[
            "claim",
            "experiment",
            "test",
            "statistic",
            "p_value",
            "verdict",
        ],
    );
    for c in &claims {
        conclusions.rows.push(vec![
            c.claim.clone(),
            c.experiment.clone(),
            c.test.clone(),
            c.statistic.clone(),
            format!("{:.3e}", c.p_value),
            c.verdict.as_str().into(),
        ]);
    }
    let conclusions_html = conclusions_section(&conclusions, rows.len());
    let mut survey = study
        .file
        .report
        .as_ref()
        .and_then(|r| r.baseline.as_deref())
        .map(|b| crate::survey::pages(study, rows, b));
    if let Some(s) = &survey {
        figures.splice(0..0, s.figures.iter().cloned());
    }
    tables.push(conclusions);
    if let Some(s) = survey.as_mut() {
        tables.append(&mut s.tables);
    }
    tables.extend([success, lengths]);
    if bootstrap {
        tables.push(boot);
    }
    tables.extend([reg, versus, versus_reg]);

    // Files: every figure and table, then (below) the page, last.
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for (file, _, svg) in &figures {
        let p = out.join("figures").join(file);
        if opts.pdf {
            let pdf = bugnav_viz::pdf::svg_to_pdf(svg)
                .map_err(|e| ReportError(format!("{file}: {e}")))?;
            files.push((p.with_extension("pdf"), pdf));
        }
        files.push((p, svg.clone().into_bytes()));
    }
    for t in &tables {
        for (ext, text) in [
            ("csv", t.csv()),
            ("md", format!("## {}\n\n{}", t.title, t.markdown())),
        ] {
            files.push((
                out.join("tables").join(format!("{}.{ext}", t.name)),
                text.into_bytes(),
            ));
        }
    }
    bugnav_mapio::fileio::write_atomic_all(&files).map_err(|e| ReportError(e.to_string()))?;
    for (file, caption, svg) in &figures {
        // Box plots of successes only start hidden; the page's switch shows them instead.
        let class = if file.ends_with("_length_all.svg") {
            "length-all"
        } else if file.ends_with("_length_successes.svg") {
            "length-successes"
        } else {
            "other"
        };
        let pdf = if opts.pdf {
            let p = file.replace(".svg", ".pdf");
            format!(" · <a href=\"figures/{p}\">{p}</a>")
        } else {
            String::new()
        };
        let _ = writeln!(
            sections,
            "<figure id=\"{file}\" class=\"{class}\">{svg}<figcaption>{caption} (<a href=\"figures/{file}\">{file}</a>{pdf})</figcaption></figure>"
        );
    }
    let mut html = String::new();
    let _ = write!(
        html,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>bugnav report: {name}</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 12px; }}
th, td {{ border: 1px solid #ccc; padding: 2px 6px; text-align: right; }}
th {{ background: #f3f3f3; }}
figure {{ margin: 1.5em 0; }} figcaption {{ font-size: 13px; color: #444; }}
svg {{ max-width: 100%; height: auto; border: 1px solid #eee; }}
.note {{ background: #f8f8f0; border-left: 4px solid #cc9; padding: .5em 1em; }}
figure.length-successes {{ display: none; }}
body.successes-only figure.length-successes {{ display: block; }}
body.successes-only figure.length-all {{ display: none; }}
.switch {{ position: sticky; top: 0; background: white; padding: .4em 0; border-bottom: 1px solid #eee; }}
{survey_css}</style></head><body>
<h1>bugnav report: {name}</h1>
<p>{episodes} episodes from <code>{dir}</code> (study <code>{name}</code>, seed {seed}), made by bugnav {version}.</p>
<p class="note">Success rates carry 95 % Wilson score intervals. Box plots follow the authors' convention
(Tukey hinges, whiskers to the most extreme value within 1.5 IQR, outliers as grey dots, the mean as a circle,
y clipped at 10), failures included unless marked "successes only". {bootstrap_note} Regressions: OLS of length / A* on the noise level;
logistic regression of success by maximum likelihood, with McFadden's pseudo-R^2; and the OLS line through the
success rates, which is what the paper's appendix C tables actually report.</p>
{no_path}{ignored}"#,
        name = crate::charts::esc(&study.file.name),
        episodes = rows.len(),
        dir = crate::charts::esc(&dir.display().to_string()),
        no_path = no_path_note(rows),
        ignored = ignored_note(study),
        seed = study.file.seed,
        version = env!("CARGO_PKG_VERSION"),
        bootstrap_note = if bootstrap {
            format!(
                "Bootstrap tests: two-sample, pooled\nresampling, statistic = difference of means, {} resamples, two-sided, alpha = {ALPHA} (the paper states\nneither the statistic nor alpha: these are assumptions).",
                opts.resamples
            )
        } else {
            "The pairwise bootstrap tests are left out of this study ([report] bootstrap = false)."
                .to_string()
        },
        // The survey's ranking matrices, side by side.
        survey_css = if survey.is_some() {
            "table.survey { display: inline-table; vertical-align: top; margin-right: 1em; }\n"
        } else {
            ""
        },
    );
    html.push_str(crate::toc::MARK);
    html.push_str(concat!(
        "<div class=\"switch\"><label><input type=\"checkbox\" id=\"successes-only\"> ",
        "box plots of successful runs only (the paper includes failures)</label></div>\n",
        "<script>\ndocument.getElementById('successes-only').addEventListener('change', function (e) {\n",
        "  document.body.classList.toggle('successes-only', e.target.checked);\n});\n</script>\n"
    ));
    html.push_str(&conclusions_html);
    if let Some(s) = &survey {
        html.push_str(&s.html);
    }
    html.push_str("<h2 id=\"figures\">Figures</h2>\n");
    html.push_str(&sections);
    for t in tables.iter().filter(|t| t.name != "conclusions") {
        let _ = write!(
            html,
            "<h2 id=\"table-{n}\">{}</h2>\n<p><a href=\"tables/{n}.csv\">{n}.csv</a> · <a href=\"tables/{n}.md\">{n}.md</a></p>\n{}\n",
            t.title,
            t.html(),
            n = t.name
        );
    }
    html.push_str("</body></html>\n");
    let html = crate::toc::with_contents(&html);
    let index = out.join("index.html");
    bugnav_mapio::write_atomic(&index, html.as_bytes()).map_err(|e| ReportError(e.to_string()))?;
    Ok(ReportSummary {
        index,
        figures: figures.len(),
        tables: tables.len(),
        paper_table,
    })
}

/// The spread of a cell's success rate across the study's map sets (`map_sets`): the
/// number of sets with episodes in the cell, and the lowest and highest rate among
/// them, %. One set gives its own rate twice.
fn set_spread(e: &Experiment, sel: &[&Row]) -> (usize, f64, f64) {
    let mut per_set: std::collections::BTreeMap<usize, (u64, u64)> = Default::default();
    for r in sel {
        let s = per_set
            .entry(e.environments.map_set(r.env_index as usize))
            .or_default();
        s.0 += u64::from(r.success);
        s.1 += 1;
    }
    let rates = per_set.values().map(|(k, n)| 100.0 * *k as f64 / *n as f64);
    let lo = rates.clone().fold(f64::INFINITY, f64::min);
    let hi = rates.fold(f64::NEG_INFINITY, f64::max);
    (per_set.len(), lo, hi)
}

/// The Conclusions section of the page: each claim with its verdict, or a note that
/// the study has none of the paper's experiments.
fn conclusions_section(t: &Table, episodes: usize) -> String {
    let mut s = String::from("<h2 id=\"conclusions\">Conclusions</h2>\n");
    if t.rows.is_empty() {
        s.push_str("<p>This study has none of the paper's experiments, so none of its conclusions is tested here.</p>\n");
        return s;
    }
    let e = crate::charts::esc;
    let _ = write!(
        s,
        "<p>Each claim the paper draws from its figures, tested on the {episodes} episodes of this run \
         (all map sets pooled) at alpha = {ALPHA}; the tests and their assumptions are in the \
         table's test column (<a href=\"tables/conclusions.csv\">conclusions.csv</a>).</p>\n<table><thead><tr>\
         <th>claim</th><th>test</th><th>statistic</th><th>p</th><th>verdict</th></tr></thead><tbody>"
    );
    for r in &t.rows {
        let colour = match r[5].as_str() {
            "holds" => "#1a7f37",
            "fails" => "#cf222e",
            _ => "#9a6700",
        };
        let _ = write!(
            s,
            "<tr><td style=\"text-align:left\">{}</td><td style=\"text-align:left\">{}</td><td>{}</td><td>{}</td>\
             <td style=\"color:{colour};font-weight:bold\">{}</td></tr>",
            e(&r[0]),
            e(&r[2]),
            e(&r[3]),
            e(&r[4]),
            e(&r[5])
        );
    }
    s.push_str("</tbody></table>\n");
    s
}

/// The page's note on noise settings that an algorithm of the study does not read (empty
/// if there are none); the success table marks those cells in its "ignored noise" column.
fn ignored_note(study: &Study) -> String {
    let ignored = study.ignored_noise();
    if ignored.is_empty() {
        return String::new();
    }
    let items: Vec<String> = ignored
        .iter()
        .map(|i| {
            format!(
                "<li>{}: {} ignores {} ({})</li>",
                crate::charts::esc(&i.experiment),
                i.algorithm,
                i.setting,
                bugnav_sim::registry::why_ignored(i.setting)
            )
        })
        .collect();
    format!(
        "<div class=\"note\" id=\"ignored-noise\"><p>Some cells set noise that their algorithm does not read; \
         the success table marks them (column \"ignored noise\"), and their differences from the noise-free \
         cell are sampling only:</p><ul>{}</ul></div>\n",
        items.join("")
    )
}

/// " (cf. the paper's Fig. N)" for the paper's own study, else nothing.
fn cite(is_paper: bool, experiment: &str, kind: crate::paper::Kind) -> String {
    crate::paper::figure(is_paper, experiment, kind)
        .map_or(String::new(), |f| format!(" (cf. the paper's {f})"))
}

/// The page's note on episodes whose environment has no A* path (empty if there are
/// none): their length / A* is undefined, so the length statistics leave them out, while
/// the success rates count them.
fn no_path_note(rows: &[Row]) -> String {
    match bugnav_study::summary::no_astar_path(rows) {
        (0, _) => String::new(),
        (episodes, envs) => format!(
            "<p class=\"note\" id=\"no-astar-path\">{episodes} episodes in {envs} environments have no A* path from start to target: their length / A* is undefined, so the length statistics leave them out; the success rates count them.</p>\n"
        ),
    }
}
