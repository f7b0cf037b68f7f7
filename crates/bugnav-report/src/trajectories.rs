//! The report's trajectory figures: a few episodes of one environment re-run with their
//! trajectories and drawn as small multiples, one panel per algorithm (an experiment
//! without a noise axis, like the paper's Fig. 13) or one panel per noise level (a
//! sweep, like the paper's Figs. 15, 17 and 19), same map and scale in every panel.
//!
//! Kept out of `report.rs` so that the figures and the statistics can change apart.

use bugnav_study::runner::{episode_environment, run_one};
use bugnav_study::study::{AXES, Study};
use bugnav_viz::panels::{EventKind, Panel, SmallMultiples};

use crate::charts::colour;
use crate::paper;
use crate::report::{ReportError, sweep_axis};

/// Colours of the noise levels in a sweep's panels (Dark2, then grey).
const LEVELS: [&str; 8] = [
    "#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666",
];

/// The environment to draw: `--env` if given, else the study's `[report] env`, else 0.
/// It must exist in every experiment, so that each figure shows the same index.
pub(crate) fn environment(study: &Study, flag: Option<usize>) -> Result<usize, ReportError> {
    let env = flag
        .or_else(|| study.file.report.as_ref().map(|r| r.env))
        .unwrap_or(0);
    let fewest = study
        .experiments
        .iter()
        .min_by_key(|e| e.environments.len())
        .map(|e| (e.name.as_str(), e.environments.len()));
    match fewest {
        Some((name, n)) if env >= n => {
            let from = if flag.is_some() {
                "--env"
            } else {
                "report.env in study.toml"
            };
            Err(ReportError(format!(
                "{from} {env} is out of range: valid environments are 0 to {} (experiment '{name}' has {n})",
                n.saturating_sub(1)
            )))
        }
        _ => Ok(env),
    }
}

/// A human outcome for a panel's subtitle.
fn outcome(row: &bugnav_study::row::Row) -> String {
    let what = if row.success {
        "reached the goal".to_string()
    } else if row.outcome == "time_limit" {
        "time limit".to_string()
    } else {
        row.outcome.replace('_', " ")
    };
    if row.normalized_length.is_finite() {
        format!(
            "{what}, {:.1} m ({:.2} x A*)",
            row.length_m, row.normalized_length
        )
    } else {
        format!("{what}, {:.1} m", row.length_m)
    }
}

/// The trajectory figures as (file, caption, SVG), one per experiment, of environment
/// `env` (checked by [`environment`]).
pub(crate) fn figures(study: &Study, env: usize) -> Vec<(String, String, String)> {
    let is_paper = paper::is_paper_study(study);
    let mut out = Vec::new();
    for (x, e) in study.experiments.iter().enumerate() {
        let axis = sweep_axis(e);
        let a_count = e.algorithms.len();
        // (title, colour, algorithm, cell) of each panel.
        let runs: Vec<(String, &'static str, usize, usize)> = match axis {
            None => e
                .algorithms
                .iter()
                .enumerate()
                .map(|(k, a)| (a.name.to_string(), colour(a.name), k, 0))
                .collect(),
            Some(k) => {
                let a = a_count - 1;
                (0..e.cells.len())
                    .map(|c| {
                        (
                            format!(
                                "{}, {} = {}",
                                e.algorithms[a].name,
                                AXES[k].replace('_', " "),
                                e.cells[c].values()[k]
                            ),
                            LEVELS[c % LEVELS.len()],
                            a,
                            c,
                        )
                    })
                    .collect()
            }
        };
        let offset: u64 = study.experiments[..x].iter().map(|p| p.episodes()).sum();
        let per_env = (e.cells.len() * a_count) as u64 * e.trials as u64;
        let mut map = None;
        let mut panels = Vec::new();
        for (title, color, algorithm, cell) in runs {
            let local = (cell * a_count + algorithm) as u64 * e.trials as u64;
            let Some(key) = study.episode(offset + env as u64 * per_env + local) else {
                continue;
            };
            let Ok((world, astar)) = episode_environment(study, &key) else {
                continue;
            };
            let (row, res) = run_one(study, &key, &world, astar, true);
            let events = res
                .trajectory
                .iter()
                .filter(|s| s.events.hit || s.events.leave)
                .flat_map(|s| {
                    let p = s.pose.position;
                    [
                        s.events.hit.then_some((p, EventKind::Hit)),
                        s.events.leave.then_some((p, EventKind::Leave)),
                    ]
                })
                .flatten()
                .collect();
            panels.push(Panel {
                title,
                subtitle: outcome(&row),
                path: res.trajectory.iter().map(|s| s.pose.position).collect(),
                color,
                events,
            });
            map.get_or_insert(world.map.clone());
        }
        let Some(map) = map else { continue };
        let place = e.environments.name(env);
        let title = format!("{}: trajectories in {place} (environment {env})", e.name);
        let svg = SmallMultiples::new(&map, &title, panels).render();
        let what = match axis {
            None => format!("every algorithm in {place}, one panel each"),
            Some(k) => format!(
                "{} at each {} level in {place}, one panel each",
                e.algorithms[a_count - 1].name,
                AXES[k].replace('_', " ")
            ),
        };
        let cite = paper::figure(is_paper, &e.name, paper::Kind::Trajectories)
            .map_or(String::new(), |f| format!(" (cf. the paper's {f})"));
        let slug = e.name.replace(|c: char| !c.is_ascii_alphanumeric(), "_");
        out.push((
            format!("{slug}_trajectories.svg"),
            format!("{}: {what}{cite}", e.name),
            svg,
        ));
    }
    out
}
