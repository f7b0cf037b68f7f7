//! Joining the shards of a sweep (`bugnav merge OUT DIR...`).
//!
//! The shards must come from the same study file and together hold every episode
//! exactly once; anything missing or duplicated is reported by episode id, never
//! silently accepted. The merged folder is byte for byte the folder an unsharded sweep
//! writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::output::{ResultsWriter, read_rows};
use crate::row::Row;
use crate::runner::{Shard, provenance, provenance_value};
use crate::study::StudyFile;

/// Why shards could not be merged.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct MergeError(pub String);

/// Ids as compact ranges: "3, 7-9, 12".
fn ranges(ids: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len() && ids[j + 1] == ids[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            ids[i].to_string()
        } else {
            format!("{}-{}", ids[i], ids[j])
        });
        i = j + 1;
    }
    let shown = out.len().min(20);
    let more = if out.len() > shown {
        format!(" and {} more ranges", out.len() - shown)
    } else {
        String::new()
    };
    out[..shown].join(", ") + &more
}

/// What a merge wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct MergeSummary {
    /// Episodes written.
    pub episodes: u64,
    /// Shard folders read.
    pub shards: usize,
}

/// Merges the shard folders `dirs` into `out`.
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<MergeSummary, MergeError> {
    let err = |m: String| MergeError(m);
    if dirs.is_empty() {
        return Err(err("no shard folders given".into()));
    }
    let mut text: Option<(String, PathBuf)> = None;
    let mut study_episodes = None;
    let mut by_id: BTreeMap<u64, Vec<(Row, usize)>> = BTreeMap::new();
    for (k, dir) in dirs.iter().enumerate() {
        let study_path = dir.join("study.toml");
        let t = std::fs::read_to_string(&study_path).map_err(|e| {
            err(format!(
                "{}: not a results folder ({e})",
                study_path.display()
            ))
        })?;
        match &text {
            Some((first, from)) if *first != t => {
                return Err(err(format!(
                    "{} and {}: the shards come from different study files",
                    from.display(),
                    study_path.display()
                )));
            }
            None => text = Some((t, study_path.clone())),
            _ => {}
        }
        let p = std::fs::read_to_string(dir.join("provenance.json")).map_err(|_| {
            err(format!(
                "{}: the shard has not finished (no provenance.json); resume it first",
                dir.display()
            ))
        })?;
        if provenance_value(&p, "complete").as_deref() != Some("true") {
            return Err(err(format!(
                "{}: the shard is incomplete (provenance.json); resume it first",
                dir.display()
            )));
        }
        let n: u64 = provenance_value(&p, "study_episodes")
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| {
                err(format!(
                    "{}: provenance.json lacks study_episodes",
                    dir.display()
                ))
            })?;
        if *study_episodes.get_or_insert(n) != n {
            return Err(err(format!(
                "{}: the shard counts {n} episodes in the study, others differ",
                dir.display()
            )));
        }
        let (rows, dropped) = read_rows(&dir.join("runs.csv")).map_err(|e| err(e.to_string()))?;
        if dropped {
            return Err(err(format!(
                "{}: runs.csv has an unreadable row",
                dir.join("runs.csv").display()
            )));
        }
        for r in rows {
            by_id.entry(r.episode).or_default().push((r, k));
        }
    }
    let (text, _) = text.expect("at least one shard");
    let total = study_episodes.expect("at least one shard");
    let duplicated: Vec<u64> = by_id
        .iter()
        .filter(|(_, v)| v.len() > 1)
        .map(|(id, _)| *id)
        .collect();
    let missing: Vec<u64> = (0..total).filter(|id| !by_id.contains_key(id)).collect();
    let beyond: Vec<u64> = by_id.keys().copied().filter(|id| *id >= total).collect();
    let mut problems = Vec::new();
    if !missing.is_empty() {
        problems.push(format!(
            "{} episodes missing: {}",
            missing.len(),
            ranges(&missing)
        ));
    }
    if !duplicated.is_empty() {
        let names: Vec<String> = duplicated
            .iter()
            .take(1)
            .map(|id| {
                let folders: Vec<String> = by_id[id]
                    .iter()
                    .map(|(_, k)| dirs[*k].display().to_string())
                    .collect();
                format!("episode {id} is in {}", folders.join(" and "))
            })
            .collect();
        problems.push(format!(
            "{} episodes duplicated: {} ({})",
            duplicated.len(),
            ranges(&duplicated),
            names.join("")
        ));
    }
    if !beyond.is_empty() {
        problems.push(format!(
            "episodes beyond the study's {total}: {}",
            ranges(&beyond)
        ));
    }
    if !problems.is_empty() {
        return Err(err(format!("cannot merge: {}", problems.join("; "))));
    }
    let name = toml::from_str::<StudyFile>(&text)
        .map(|f| f.name)
        .map_err(|e| err(format!("study.toml: {e}")))?;
    std::fs::create_dir_all(out).map_err(|e| err(format!("{}: {e}", out.display())))?;
    for f in ["runs.csv", "runs.parquet", "runs.csv.part"] {
        if out.join(f).exists() {
            return Err(err(format!(
                "{}: already holds results ({f}); choose another folder",
                out.display()
            )));
        }
    }
    let write = |name: &str, t: &str| {
        bugnav_mapio::write_atomic(&out.join(name), t.as_bytes()).map_err(|e| err(e.to_string()))
    };
    write("study.toml", &text)?;
    let mut writer = ResultsWriter::create(out).map_err(|e| err(e.to_string()))?;
    for (_, mut v) in by_id {
        writer
            .write(v.remove(0).0)
            .map_err(|e| err(e.to_string()))?;
    }
    let written = writer.finish().map_err(|e| err(e.to_string()))?;
    write(
        "provenance.json",
        &provenance(&name, &text, Shard::WHOLE, total, written),
    )?;
    Ok(MergeSummary {
        episodes: written,
        shards: dirs.len(),
    })
}
