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
            "{} ({} environments x {} trials)",
            e.name,
            e.environments.len(),
            e.trials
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
