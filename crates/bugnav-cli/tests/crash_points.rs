//! The crash-point harness: a sweep, a resumed sweep and a merge are killed (SIGKILL) at
//! every write, rename, fsync, fdatasync, unlink and ftruncate they make, one at a time,
//! and then run again; the results must equal an uninterrupted run's byte for byte, and
//! no temporary file may be left. Also two kills in a row: one in the run, one in the
//! restart.
//!
//! How: `strace -e inject=SYSCALL:signal=SIGKILL:when=N` delivers SIGKILL when the
//! process enters its N-th call of SYSCALL. The calls are first counted from an strace
//! log of the same command (all file work happens on the main thread, so its counts are
//! the ones strace's per-thread counters see). `.ci/run` installs Debian's `strace`.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::*;

/// The system calls a crash may interrupt.
const SYSCALLS: [&str; 6] = [
    "write",
    "rename",
    "fsync",
    "fdatasync",
    "unlink",
    "ftruncate",
];
/// The files a finished results folder holds.
const FILES: [&str; 5] = [
    "runs.csv",
    "runs.parquet",
    "study.toml",
    "provenance.json",
    ".bugnav.lock",
];

fn study() -> String {
    repo("crates/bugnav-cli/tests/data/crash.toml")
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_bugnav")
}

/// `strace` must be installed (`.ci/run` does it): the harness is not skipped.
fn require_strace() {
    let ok = Command::new("strace")
        .arg("-V")
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        ok,
        "the crash-point harness needs strace (apt-get install strace; .ci/run installs it)"
    );
}

/// Runs bugnav with `args`, quietly; true if it exited 0.
fn run(args: &[&str]) -> bool {
    Command::new(bin())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("bugnav runs")
        .success()
}

/// Runs the command again after a kill: true if it finished the job, or refused because
/// the job was already finished (a kill after the last file was in place, while the
/// summary was printed).
fn finish(args: &[&str]) -> bool {
    let o = Command::new(bin())
        .args(args)
        .output()
        .expect("bugnav runs");
    let err = String::from_utf8_lossy(&o.stderr);
    o.status.success()
        || err.contains("already holds the complete results")
        || err.contains("already holds the merged results")
}

/// How many times the main thread of `bugnav args` calls each of [`SYSCALLS`].
fn count_calls(args: &[&str], scratch: &Path) -> Vec<(&'static str, usize)> {
    let log = scratch.with_extension("strace");
    let status = Command::new("strace")
        .args(["-f", "-qq", "-o"])
        .arg(&log)
        .args(["-e".to_string(), format!("trace={}", SYSCALLS.join(","))])
        .arg(bin())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("strace runs");
    assert!(status.success(), "bugnav {args:?} under strace failed");
    let text = std::fs::read_to_string(&log).unwrap();
    let _ = std::fs::remove_file(&log);
    let main_pid = text
        .split_whitespace()
        .next()
        .unwrap_or_default()
        .to_string();
    SYSCALLS
        .iter()
        .map(|name| {
            let call = format!("{name}(");
            let n = text
                .lines()
                .filter(|l| {
                    let mut w = l.split_whitespace();
                    w.next() == Some(main_pid.as_str())
                        && w.next().is_some_and(|c| c.starts_with(&call))
                })
                .count();
            (*name, n)
        })
        .collect()
}

/// Runs `bugnav args` under strace, killed at the `when`-th call of `syscall`. Returns
/// whether it was killed (false: it finished before reaching that call).
fn kill_at(args: &[&str], syscall: &str, when: usize) -> bool {
    signal_at(args, syscall, when, "SIGKILL")
}

/// Runs `bugnav args` under strace, sent `signal` at the `when`-th call of `syscall`.
/// Returns whether it exited unsuccessfully.
fn signal_at(args: &[&str], syscall: &str, when: usize, signal: &str) -> bool {
    let status = Command::new("strace")
        .args(["-f", "-qq", "-o", "/dev/null"])
        .args(["-e".to_string(), format!("trace={syscall}")])
        .args([
            "-e".to_string(),
            format!("inject={syscall}:signal={signal}:when={when}"),
        ])
        .arg(bin())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("strace runs");
    !status.success()
}

/// A copy of the folder `from` (flat: results folders have no subfolders here).
fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// The folder holds exactly the finished files, equal to the reference's.
fn assert_same(dir: &Path, reference: &Path, what: &str) {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = FILES.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(names, expected, "{what}: left other files behind");
    for f in FILES.iter().filter(|f| !f.starts_with('.')) {
        let (a, b) = (
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(reference.join(f)).unwrap(),
        );
        assert!(a == b, "{what}: {f} differs from the uninterrupted run's");
    }
}

/// Complete rows on disk: the longer of `runs.csv.part` and `runs.csv` (lines after the
/// header that end in a newline).
fn rows_on_disk(dir: &Path) -> usize {
    ["runs.csv.part", "runs.csv"]
        .iter()
        .map(|f| {
            std::fs::read(dir.join(f)).map_or(0, |b| {
                b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1)
            })
        })
        .max()
        .unwrap_or(0)
}

fn sweep_args(out: &Path) -> Vec<String> {
    vec![
        "sweep".into(),
        study(),
        "--out".into(),
        out.display().to_string(),
        "--jobs".into(),
        "1".into(),
    ]
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Every crash point of `args` (writing `dir`, prepared each time by `prepare`; `None`:
/// removed): killed there, then run again, the folder must equal `reference`. Returns
/// the number of kill points that killed.
fn every_crash_point(
    what: &str,
    dir: &Path,
    prepare: Option<&dyn Fn()>,
    args: &[String],
    reference: &Path,
) -> usize {
    let prepare = || match prepare {
        Some(p) => p(),
        None => {
            let _ = std::fs::remove_dir_all(dir);
        }
    };
    prepare();
    let counts = count_calls(&strs(args), dir);
    let mut killed = 0;
    for (syscall, n) in counts {
        for when in 1..=n {
            prepare();
            let before = rows_on_disk(dir);
            let k = kill_at(&strs(args), syscall, when);
            // A kill never destroys finished rows: they are never removed before their
            // copy is durable.
            let after = rows_on_disk(dir);
            assert!(
                after >= before,
                "{what}: a kill at {syscall} #{when} left {after} rows on disk, there were {before}"
            );
            // Timing-free calls must be reached again exactly (fdatasync depends on the
            // clock: at most once a second).
            assert!(
                k || syscall == "fdatasync",
                "{what}: the run was not killed at {syscall} #{when} of {n}"
            );
            killed += usize::from(k);
            assert!(
                finish(&strs(args)),
                "{what}: the restart after a kill at {syscall} #{when} failed"
            );
            assert_same(
                dir,
                reference,
                &format!("{what}, killed at {syscall} #{when}"),
            );
        }
    }
    killed
}

struct Fixture {
    root: PathBuf,
    reference: PathBuf,
}

fn fixture(name: &str) -> Fixture {
    require_strace();
    let root = tmp(name);
    std::fs::create_dir_all(&root).unwrap();
    let reference = root.join("reference");
    assert!(run(&strs(&sweep_args(&reference))));
    Fixture { root, reference }
}

#[test]
fn a_fresh_sweep_killed_at_every_crash_point_finishes_identically() {
    let f = fixture("crash-fresh");
    let dir = f.root.join("run");
    let args = sweep_args(&dir);
    let killed = every_crash_point("fresh sweep", &dir, None, &args, &f.reference);
    eprintln!("fresh sweep: {killed} kill points");
    assert!(killed >= 30, "only {killed} kill points");
    let _ = std::fs::remove_dir_all(&f.root);
}

#[test]
fn a_resumed_sweep_and_two_kills_in_a_row_finish_identically() {
    let f = fixture("crash-resume");
    let dir = f.root.join("run");
    let args = sweep_args(&dir);
    let mut total = 0;
    // States left by a first kill: early (just after the header), mid-rows, at the end;
    // and by a Ctrl-C (SIGINT) mid-rows, which closes the files with fewer rows.
    let firsts = [
        ("write", 4, "SIGKILL"),
        ("write", 9, "SIGKILL"),
        ("rename", 3, "SIGKILL"),
        ("fsync", 6, "SIGKILL"),
        ("write", 8, "SIGINT"),
    ];
    for (syscall, mut when, signal) in firsts {
        let state = |when: usize| f.root.join(format!("state-{syscall}-{when}-{signal}"));
        let _ = std::fs::remove_dir_all(state(when));
        // A Ctrl-C lets the episodes in progress finish: the worker may have finished all
        // twelve (a few milliseconds) before the main thread's eighth write, and then the
        // sweep rightly completes. Earlier writes leave it less time, down to the header.
        while !signal_at(&strs(&sweep_args(&state(when))), syscall, when, signal) {
            assert!(
                signal == "SIGINT" && when > 4,
                "a {signal} at {syscall} #{when} did not stop the sweep"
            );
            when -= 1;
            let _ = std::fs::remove_dir_all(state(when));
        }
        let state = state(when);
        let killed = every_crash_point(
            &format!("restart after a {signal} at {syscall} #{when}"),
            &dir,
            Some(&|| copy_dir(&state, &dir)),
            &args,
            &f.reference,
        );
        total += killed;
    }
    eprintln!("resumed sweeps (second kill): {total} kill points");
    assert!(total >= 60, "only {total} kill points");
    let _ = std::fs::remove_dir_all(&f.root);
}

#[test]
fn a_merge_killed_at_every_crash_point_finishes_identically() {
    let f = fixture("crash-merge");
    let shards: Vec<PathBuf> = (1..=2).map(|k| f.root.join(format!("shard{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        let mut a = sweep_args(s);
        a.extend(["--shard".into(), format!("{}/2", k + 1)]);
        assert!(run(&strs(&a)));
    }
    let dir = f.root.join("merged");
    let mut args = vec![
        "merge".to_string(),
        "--out".to_string(),
        dir.display().to_string(),
    ];
    args.extend(shards.iter().map(|s| s.display().to_string()));
    let killed = every_crash_point("merge", &dir, None, &args, &f.reference);
    eprintln!("merge: {killed} kill points");
    assert!(killed >= 20, "only {killed} kill points");
    let _ = std::fs::remove_dir_all(&f.root);
}
