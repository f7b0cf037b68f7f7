//! The results folder as a unit of work: one writer at a time, durable renames, and
//! `provenance.json`.
//!
//! Why a lock: two sweeps (two shards, or the same command twice) writing into one
//! folder would interleave rows, and the survivor would call the mixture complete. Every
//! command that writes a results folder (`sweep`, `study`, `merge`, `report`) first takes
//! an exclusive advisory lock on `DIR/.bugnav.lock` ([`FolderLock`]); the kernel releases
//! it when the process ends however it ends, so a killed sweep never leaves a stale lock.
//! The file holds the holder's PID, which the refusal names.
//!
//! Why fsync the folder: a rename is only durable once the folder's own entry is on disk;
//! without it a power loss after "renamed" may bring back the old name.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The lock file's name inside a results folder.
pub const LOCK_FILE: &str = ".bugnav.lock";

/// An exclusive lock on a results folder, held until dropped (or the process ends).
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
    dir: PathBuf,
}

impl FolderLock {
    /// Takes the lock on `dir` (which must exist), or says who holds it. `flag` names the
    /// folder's flag or argument in the message (`--out`, `OUT`, `DIR`).
    ///
    /// ```
    /// use bugnav_study::folder::FolderLock;
    /// let dir = std::env::temp_dir().join(format!("bugnav-lock-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir).unwrap();
    /// let held = FolderLock::acquire(&dir, "--out").unwrap();
    /// let refused = FolderLock::acquire(&dir, "--out").unwrap_err();
    /// assert!(refused.contains(&format!("PID {}", std::process::id())), "{refused}");
    /// drop(held);
    /// assert!(FolderLock::acquire(&dir, "--out").is_ok());
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn acquire(dir: &Path, flag: &str) -> Result<FolderLock, String> {
        let path = dir.join(LOCK_FILE);
        let fail = |e: std::io::Error| format!("{flag} {}: cannot lock: {e}", dir.display());
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(fail)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                let holder = match text.trim().parse::<u32>() {
                    Ok(pid) => format!("PID {pid}"),
                    Err(_) => "a process that is starting".to_string(),
                };
                return Err(format!(
                    "{flag} {}: in use by another bugnav ({holder}); wait for it to finish, or use another folder",
                    dir.display()
                ));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(fail(e)),
        }
        // Ours now: record who holds it.
        file.set_len(0).map_err(fail)?;
        file.rewind().map_err(fail)?;
        file.write_all(format!("{}\n", std::process::id()).as_bytes())
            .map_err(fail)?;
        Ok(FolderLock {
            _file: file,
            dir: dir.to_path_buf(),
        })
    }

    /// The locked folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

/// Makes the folder's entries (renames, new files) durable.
pub fn sync_dir(dir: &Path) -> std::io::Result<()> {
    File::open(dir)?.sync_all()
}

/// Removes what an interrupted writer of this folder may have left: the temporary files
/// of atomic writes (`.NAME.PID.N.tmp`) and a half-written `runs.csv.part.new`. Only
/// called with the folder's lock held, so none of them belongs to a live writer.
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let ours = (name.starts_with('.') && name.ends_with(".tmp") && name != LOCK_FILE)
            || name.ends_with(".part.new");
        if ours && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// One input file a study read, and the hash of its content when the sweep started.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFile {
    /// The file, as resolved (absolute).
    pub path: String,
    /// FNV-1a (64 bit) of its bytes (for a map_server YAML, followed by its image's).
    pub fnv1a: String,
}

/// `provenance.json`: what made a results folder and how far it got.
///
/// Written (atomically) before the first row, so that a resumed sweep can check that
/// its inputs are unchanged, and again at the end (or on Ctrl-C) with the count.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The bugnav version that wrote the folder.
    pub bugnav_version: String,
    /// The study's name.
    pub study: String,
    /// FNV-1a (64 bit) of the study file's text, hexadecimal.
    pub study_file_fnv1a: String,
    /// The folder that the study's relative `folder =` paths are relative to (absent
    /// when the study has none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study_dir: Option<String>,
    /// The environment files the study reads, with their hashes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputFile>,
    /// Episodes of the whole study.
    pub study_episodes: u64,
    /// The shard, `K/N` (absent for the whole study).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// Episodes of this folder (of its shard).
    pub episodes: u64,
    /// Episodes written.
    pub written: u64,
    /// Whether every episode is written.
    pub complete: bool,
}

impl Provenance {
    /// Reads `DIR/provenance.json`: `Ok(None)` when there is none, an error naming the
    /// file when it is not one of ours.
    pub fn read(dir: &Path) -> Result<Option<Provenance>, String> {
        let path = dir.join("provenance.json");
        match std::fs::read(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("{}: cannot read: {e}", path.display())),
            Ok(bytes) => serde_json::from_slice(&bytes)
                .map(Some)
                .map_err(|e| format!("{}: not a bugnav provenance.json ({e})", path.display())),
        }
    }

    /// The file's text (pretty JSON, one key a line, a final newline).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("provenance serialises") + "\n"
    }

    /// Writes `DIR/provenance.json` atomically and durably.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        bugnav_mapio::write_atomic(&dir.join("provenance.json"), self.to_json().as_bytes())
            .map_err(|e| e.to_string())
    }
}

/// The hash of a map file's content, as recorded in [`InputFile`]: the bytes of every
/// file that reading the map reads ([`bugnav_env::load::input_files`]: the file, and for a
/// map_server YAML its image after it).
pub fn input_hash(path: &Path) -> Result<u64, String> {
    let mut bytes = Vec::new();
    for f in bugnav_env::load::input_files(path).map_err(|e| e.to_string())? {
        bytes.extend(std::fs::read(&f).map_err(|e| format!("{}: cannot read: {e}", f.display()))?);
    }
    Ok(bugnav_sim::seeds::fnv1a(&bytes))
}
