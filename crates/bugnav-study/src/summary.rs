//! Success rates and median normalised lengths per experiment, noise level and
//! algorithm, as a plain-text table (the full statistics are the report's).

use std::fmt::Write;

use crate::row::Row;
use crate::study::Study;

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Episodes whose environment has no A* path (their normalised length is NaN): how many,
/// and in how many (experiment, environment) pairs. The summary line and the report say
/// so, since the length statistics leave them out.
///
/// ```
/// let rows = vec![bugnav_study::row::Row { astar_m: f64::NAN, ..Default::default() }];
/// assert_eq!(bugnav_study::summary::no_astar_path(&rows), (1, 1));
/// ```
pub fn no_astar_path(rows: &[Row]) -> (usize, usize) {
    let mut envs: Vec<(&str, &str)> = rows
        .iter()
        .filter(|r| r.astar_m.is_nan())
        .map(|r| (r.experiment.as_str(), r.environment.as_str()))
        .collect();
    let episodes = envs.len();
    envs.sort_unstable();
    envs.dedup();
    (episodes, envs.len())
}

/// `1 trial`, `2 trials`: a count and its noun.
///
/// ```
/// assert_eq!(bugnav_study::summary::plural(1, "trial"), "1 trial");
/// assert_eq!(bugnav_study::summary::plural(200, "environment"), "200 environments");
/// ```
pub fn plural(n: u64, noun: &str) -> String {
    if n == 1 {
        format!("{n} {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// The table for `rows` of `study`: one block per experiment, one line per noise cell,
/// one column per algorithm with "success % (median length / A*)".
pub fn success_table(study: &Study, rows: &[Row]) -> String {
    let mut s = String::new();
    for e in &study.experiments {
        let mine: Vec<&Row> = rows.iter().filter(|r| r.experiment == e.name).collect();
        if mine.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "{} ({} x {})",
            e.name,
            plural(e.environments.len() as u64, "environment"),
            plural(u64::from(e.trials), "trial")
        );
        let _ = write!(s, "  {:<28}", "noise");
        for a in &e.algorithms {
            let _ = write!(s, " {:>16}", a.name);
        }
        s.push('\n');
        for cell in &e.cells {
            let label: Vec<String> = cell
                .named()
                .iter()
                .filter(|(_, v)| *v != 0.0)
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            let label = if label.is_empty() {
                "none".to_string()
            } else {
                label.join(" ")
            };
            let _ = write!(s, "  {label:<28}");
            for a in &e.algorithms {
                let runs: Vec<&&Row> = mine
                    .iter()
                    .filter(|r| r.algorithm == a.name && r.noise == *cell)
                    .collect();
                if runs.is_empty() {
                    let _ = write!(s, " {:>16}", "-");
                    continue;
                }
                let rate =
                    100.0 * runs.iter().filter(|r| r.success).count() as f64 / runs.len() as f64;
                let med = median(runs.iter().map(|r| r.normalized_length).collect());
                let _ = write!(s, " {:>16}", format!("{rate:.1}% ({med:.2})"));
            }
            s.push('\n');
        }
    }
    s
}
