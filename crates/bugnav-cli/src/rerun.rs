//! `bugnav run --from DIR --episode ID`: one episode of a results folder, alone.

use std::path::Path;

use anyhow::{Result, bail};

use bugnav_sim::episode::EpisodeConfig;
use bugnav_study::output::{csv_field, csv_line, read_rows};

use crate::run::RunFiles;
use bugnav_study::row::Value;
use bugnav_study::runner::{episode_environment, run_one_observed};

/// The row as a JSON object, columns in file order.
fn row_json(columns: &[(&'static str, Value)]) -> String {
    let mut m = serde_json::Map::new();
    for (k, v) in columns {
        let j = match v {
            Value::Str(s) => serde_json::Value::from(s.clone()),
            Value::I64(x) => serde_json::Value::from(*x),
            Value::F64(x) => serde_json::Number::from_f64(*x)
                .map_or(serde_json::Value::Null, serde_json::Value::Number),
            Value::Bool(b) => serde_json::Value::from(*b),
        };
        m.insert(k.to_string(), j);
    }
    serde_json::to_string_pretty(&serde_json::Value::Object(m)).expect("a map serialises") + "\n"
}

/// Re-runs episode `id` of the results in `dir`, writing `bugnav run`'s files (made
/// ready by `prepare_out` once the episode is known to exist) and its row as
/// `summary.json`.
pub(crate) fn rerun(
    dir: &Path,
    id: u64,
    files: &RunFiles,
    prepare_out: impl FnOnce() -> Result<()>,
) -> Result<()> {
    let out = files.out;
    let (study, _) =
        bugnav_study::runner::results_study(dir).map_err(|e| anyhow::anyhow!("--from {e}"))?;
    let Some(key) = study.episode(id) else {
        bail!(
            "--episode {id}: the study in {} has episodes 0 to {}",
            dir.display(),
            study.episodes().saturating_sub(1)
        );
    };
    let (world, astar) = episode_environment(&study, &key)?;
    prepare_out()?;
    let tick_rate = EpisodeConfig::default().tick_rate;
    let ticks = (study.file.time_limit * tick_rate).round() as u64;
    let sensor = study.experiments[key.experiment].sensors[key.algorithm];
    let (row, _) = files.write(
        &world.map,
        &sensor.ray_angles(),
        tick_rate,
        ticks,
        |observer| run_one_observed(&study, &key, &world, astar, false, Some(observer)),
        |(row, _)| {
            format!(
                "episode {id}: {} in {} ({}), {}",
                row.algorithm, row.environment, row.experiment, row.outcome
            )
        },
        |(row, _)| row_json(&row.columns()),
    )?;
    // Compare with the folder's row.
    let source = ["runs.csv", "runs.csv.part"]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.exists());
    let recorded = match &source {
        Some(p) => read_rows(p)?.0.into_iter().find(|r| r.episode == id),
        None => None,
    };
    match recorded {
        Some(old) if csv_line(&old) == csv_line(&row) => {
            println!(
                "episode {id} ({} in {}, {}): {}; its row in {} is reproduced exactly; wrote {}",
                row.algorithm,
                row.environment,
                row.experiment,
                row.outcome,
                dir.display(),
                out.display()
            );
            Ok(())
        }
        Some(old) => {
            let differ: Vec<&str> = old
                .columns()
                .iter()
                .zip(row.columns())
                .filter(|((_, a), (_, b))| csv_field(a) != csv_field(b))
                .map(|((k, _), _)| *k)
                .collect();
            bail!(
                "episode {id}: the re-run differs from the row in {} in: {}",
                dir.display(),
                differ.join(", ")
            )
        }
        None => {
            println!(
                "episode {id}: {} (no row for it in {} yet); wrote {}",
                row.outcome,
                dir.display(),
                out.display()
            );
            Ok(())
        }
    }
}
