//! Sweeps that survive (issue 6): resume after SIGKILL, shards and merge, one episode alone.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use bugnav_core::rng::Pcg32;
use common::*;

const FILES: [&str; 4] = ["runs.csv", "runs.parquet", "study.toml", "provenance.json"];

fn study() -> String {
    repo("crates/bugnav-cli/tests/data/kill.toml")
}

fn same_files(a: &Path, b: &Path) {
    for f in FILES {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            !x.is_empty() && x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// The uninterrupted, unsharded sweep, run once for all tests of this file.
fn reference() -> std::path::PathBuf {
    static REFERENCE: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    REFERENCE
        .get_or_init(|| {
            let out = tmp("survive-ref");
            ok(&bugnav(&[
                "sweep",
                &study(),
                "--out",
                out.to_str().unwrap(),
                "--jobs",
                "2",
            ]));
            out
        })
        .clone()
}

#[test]
fn sigkill_at_random_moments_then_restart_gives_the_uninterrupted_files() {
    let full = reference();
    let out = tmp("survive-kill");
    let mut rng = Pcg32::new(2026);
    let mut kills = 0;
    for _ in 0..4 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_bugnav"))
            .args([
                "sweep",
                &study(),
                "--out",
                out.to_str().unwrap(),
                "--jobs",
                "2",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(100 + rng.below(500) as u64));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            kills += 1;
        }
        child.wait().unwrap();
    }
    assert!(kills >= 2, "the sweep finished before it could be killed");
    let text = ok(&bugnav(&[
        "sweep",
        &study(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]));
    same_files(&out, &full);
    assert!(
        text.contains("of 1040 episodes") || text.contains("1040 of 1040"),
        "{text}"
    );
}

#[test]
fn three_shards_merged_equal_the_unsharded_sweep_and_gaps_are_named() {
    let full = reference();
    let shards: Vec<_> = (1..=3).map(|k| tmp(&format!("survive-shard{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let text = ok(&bugnav(&[
            "sweep",
            &study(),
            "--shard",
            &format!("{}/3", k + 1),
            "--out",
            dir.to_str().unwrap(),
        ]));
        assert!(text.contains(&format!("of shard {}/3", k + 1)), "{text}");
    }
    let merged = tmp("survive-merged");
    let dirs: Vec<&str> = shards.iter().map(|d| d.to_str().unwrap()).collect();
    let mut args = vec!["merge", "--out", merged.to_str().unwrap()];
    args.extend(&dirs);
    ok(&bugnav(&args));
    same_files(&merged, &full);
    // One shard missing, or one given twice.
    let bad = tmp("survive-merged-bad");
    let o = bugnav(&["merge", "--out", bad.to_str().unwrap(), dirs[0], dirs[1]]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("episodes missing: 2, 5, 8"),
        "{err}"
    );
    let o = bugnav(&[
        "merge",
        "--out",
        bad.to_str().unwrap(),
        dirs[0],
        dirs[1],
        dirs[2],
        dirs[1],
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("episodes duplicated: 1, 4, 7"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // A shard folder is not reused for another shard.
    let o = bugnav(&["sweep", &study(), "--shard", "2/3", "--out", dirs[0]]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds shard 1/3"));
}

#[test]
fn any_episode_re_run_alone_reproduces_its_row() {
    let full = reference();
    let mut rng = Pcg32::new(99);
    for _ in 0..6 {
        let id = rng.below(1040).to_string();
        let out = tmp(&format!("survive-rerun-{id}"));
        let text = ok(&bugnav(&[
            "run",
            "--from",
            full.to_str().unwrap(),
            "--episode",
            &id,
            "--out",
            out.to_str().unwrap(),
        ]));
        assert!(text.contains("reproduced exactly"), "{text}");
        for f in ["trajectory.csv", "run.svg", "summary.json"] {
            assert!(out.join(f).exists(), "{f}");
        }
        let summary = summary(&out);
        assert_eq!(summary["episode"].as_u64().unwrap().to_string(), id);
    }
    let o = bugnav(&["run", "--from", full.to_str().unwrap(), "--episode", "5000"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("has episodes 0 to 1039"));
}
