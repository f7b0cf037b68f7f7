//! Joining the shards of a sweep (`bugnav merge --out OUT DIR...`).
//!
//! The shards must come from the same study file and together hold every episode
//! exactly once; anything missing or duplicated is reported by episode id, never
//! silently accepted. The merged folder is byte for byte the folder an unsharded sweep
//! writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::folder::{FolderLock, InputFile, Provenance, remove_stale_temporaries};
use crate::output::{ResultsWriter, read_rows};
use crate::row::Row;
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
///
/// `out` is locked against other writers, and each shard against a sweep still writing
/// it. A merge killed at any moment is finished by running it again: an unfinished merge
/// of the same study in `out` is redone from the shards; a complete one is refused.
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<MergeSummary, MergeError> {
    let err = |m: String| MergeError(m);
    if dirs.is_empty() {
        return Err(err("no shard folders given".into()));
    }
    let mut text: Option<(String, PathBuf)> = None;
    let mut first: Option<(Provenance, PathBuf)> = None;
    let mut by_id: BTreeMap<u64, Vec<(Row, usize)>> = BTreeMap::new();
    let mut locks = Vec::new();
    for (k, dir) in dirs.iter().enumerate() {
        let study_path = dir.join("study.toml");
        let t = std::fs::read_to_string(&study_path).map_err(|e| {
            err(format!(
                "{}: not a results folder ({e})",
                study_path.display()
            ))
        })?;
        let canonical = dir.canonicalize().unwrap_or_else(|_| dir.clone());
        if !locks.iter().any(|(c, _)| *c == canonical) {
            let lock = FolderLock::acquire(dir, "shard").map_err(err)?;
            locks.push((canonical, lock));
        }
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
        let p = Provenance::read(dir).map_err(err)?.ok_or_else(|| {
            err(format!(
                "{}: the shard has not finished (no provenance.json); resume it first",
                dir.display()
            ))
        })?;
        if !p.complete {
            return Err(err(format!(
                "{}: the shard is incomplete (provenance.json); resume it first",
                dir.display()
            )));
        }
        match &first {
            Some((f, from)) if f.study_episodes != p.study_episodes => {
                return Err(err(format!(
                    "{}: the shard counts {} episodes in the study, {} counts {}",
                    dir.display(),
                    p.study_episodes,
                    from.display(),
                    f.study_episodes
                )));
            }
            Some((f, from)) if !same_inputs(&f.inputs, &p.inputs) => {
                return Err(err(format!(
                    "{} and {}: the shards read different map files (provenance.json inputs differ)",
                    from.display(),
                    dir.display()
                )));
            }
            None => first = Some((p.clone(), dir.clone())),
            _ => {}
        }
        let csv = dir.join("runs.csv");
        let (rows, dropped) = read_rows(&csv).map_err(|e| err(e.to_string()))?;
        if dropped {
            return Err(err(format!(
                "{}: runs.csv has an unreadable row",
                csv.display()
            )));
        }
        if rows.len() as u64 != p.written {
            return Err(err(format!(
                "{}: runs.csv holds {} rows, provenance.json says {}; resume the shard to finish it",
                csv.display(),
                rows.len(),
                p.written
            )));
        }
        for r in rows {
            by_id.entry(r.episode).or_default().push((r, k));
        }
    }
    let (text, _) = text.expect("at least one shard");
    let (first, _) = first.expect("at least one shard");
    let total = first.study_episodes;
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
    let _lock = FolderLock::acquire(out, "OUT").map_err(err)?;
    remove_stale_temporaries(out);
    check_out(out, &text)?;
    let write = |name: &str, t: &str| {
        bugnav_mapio::write_atomic(&out.join(name), t.as_bytes()).map_err(|e| err(e.to_string()))
    };
    let provenance = |written: u64| Provenance {
        bugnav_version: env!("CARGO_PKG_VERSION").to_string(),
        study: name.clone(),
        study_file_fnv1a: format!("{:016x}", bugnav_sim::seeds::fnv1a(text.as_bytes())),
        shard: None,
        episodes: total,
        written,
        complete: written == total,
        ..first.clone()
    };
    write("study.toml", &text)?;
    Provenance {
        complete: false,
        ..provenance(0)
    }
    .write(out)
    .map_err(err)?;
    let mut writer = ResultsWriter::create(out, &[]).map_err(|e| err(e.to_string()))?;
    for (_, mut v) in by_id {
        writer
            .write(v.remove(0).0)
            .map_err(|e| err(e.to_string()))?;
    }
    let written = writer.finish().map_err(|e| err(e.to_string()))?;
    provenance(written).write(out).map_err(err)?;
    drop(locks);
    Ok(MergeSummary {
        episodes: written,
        shards: dirs.len(),
    })
}

/// Same files with the same content, in any order.
fn same_inputs(a: &[InputFile], b: &[InputFile]) -> bool {
    a.len() == b.len() && a.iter().all(|x| b.iter().any(|y| y.fnv1a == x.fnv1a))
}

/// `out` may be new, or hold an unfinished merge of the same study (redone); complete
/// results, another study's, or files that are not a merge's are refused.
fn check_out(out: &Path, text: &str) -> Result<(), MergeError> {
    let err = |m: String| MergeError(format!("{}: {m}; choose another folder", out.display()));
    let results = [
        "runs.csv",
        "runs.parquet",
        "runs.csv.part",
        "runs.parquet.part",
    ];
    let held: Vec<&str> = results
        .iter()
        .copied()
        .filter(|f| out.join(f).exists())
        .collect();
    match std::fs::read_to_string(out.join("study.toml")) {
        Ok(old) if old != text => Err(err("holds the results of another study".into())),
        Ok(_) => match Provenance::read(out) {
            Ok(Some(p)) if p.complete && p.shard.is_none() && out.join("runs.csv").exists() => {
                Err(err("already holds the merged results".into()))
            }
            Ok(Some(p)) if p.shard.is_some() => Err(err(format!(
                "holds shard {} of this study, not a merge",
                p.shard.unwrap_or_default()
            ))),
            Err(e) => Err(MergeError(e)),
            Ok(_) => Ok(()),
        },
        Err(_) if held.is_empty() => Ok(()),
        Err(_) => Err(err(format!("already holds results ({})", held.join(", ")))),
    }
}
