//! End-to-end tests of `bugnav sweep` and `bugnav study`.

mod common;

use std::process::{Command, Stdio};
use std::time::Duration;

use common::*;

#[test]
fn jobs_1_and_jobs_2_give_identical_files() {
    let (a, b) = (tmp("sweep-j1"), tmp("sweep-j2"));
    for (out, jobs) in [(&a, "1"), (&b, "2")] {
        let text = ok(&bugnav(&[
            "sweep",
            &repo("examples/studies/smoke.toml"),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            jobs,
        ]));
        assert!(text.contains("300 of 300 episodes"), "{text}");
        assert!(text.contains("drift (10 environments"), "{text}");
    }
    for f in ["runs.csv", "runs.parquet", "study.toml", "provenance.json"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            !x.is_empty() && x == y,
            "{f} differs between --jobs 1 and --jobs 2"
        );
    }
}

#[test]
fn a_bad_study_file_is_refused_before_any_work() {
    let dir = tmp("bad-study");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("study.toml");
    let text = std::fs::read_to_string(repo("examples/studies/smoke.toml")).unwrap();
    for (bad, expect) in [
        (
            text.replace("trials = 2", "trials = 2\ncolour = \"red\""),
            "unknown field `colour`",
        ),
        (
            text.replace(r#"["com", "com1", "bug2", "alg1", "alg2"]"#, "[]"),
            "algorithms: the list is empty",
        ),
        (
            text.replace("[0.0, 0.05, 0.1]", "[0.0, -0.05]"),
            "noise.odometry_sigma: must be finite and >= 0",
        ),
    ] {
        std::fs::write(&path, bad).unwrap();
        let out = dir.join("out");
        let o = bugnav(&[
            "sweep",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(path.to_str().unwrap()) && err.contains(expect),
            "expected '{expect}' in: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!out.exists(), "work started for a bad study");
    }
}

#[test]
fn ctrl_c_stops_cleanly_with_every_finished_episode_on_disk() {
    let out = tmp("sigint");
    let child = Command::new(env!("CARGO_BIN_EXE_bugnav"))
        .args([
            "study",
            "paper",
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "2",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait (up to a minute, for a loaded machine) until episodes are being written, then
    // interrupt.
    let part = out.join("runs.csv.part");
    for _ in 0..2400 {
        if std::fs::read_to_string(&part).is_ok_and(|t| t.lines().count() > 50) {
            break;
        }
        std::thread::sleep(Duration::from_millis(25));
    }
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert!(rows > 50 && rows < 10_025, "{rows} rows");
    // Every row is complete and the ids are the first ones, in order.
    for (k, line) in csv.lines().skip(1).enumerate() {
        assert_eq!(line.split(',').count(), 35, "row {k} is incomplete");
        assert_eq!(line.split(',').nth(2).unwrap(), k.to_string());
    }
    let provenance = std::fs::read_to_string(out.join("provenance.json")).unwrap();
    assert!(
        provenance.contains("\"complete\": false")
            && provenance.contains(&format!("\"written\": {rows}"))
    );
    assert!(out.join("runs.parquet").exists() && !out.join("runs.csv.part").exists());
}

#[test]
fn without_a_terminal_progress_is_a_line_at_every_tenth() {
    let out = tmp("sweep-progress");
    let study = repo("examples/studies/smoke.toml");
    let o = bugnav(&["sweep", &study, "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert_eq!(lines.len(), 10, "{err}");
    assert!(
        lines[0].starts_with("progress: 30/300 episodes (10 %), "),
        "{err}"
    );
    assert!(
        lines[9].starts_with("progress: 300/300 episodes (100 %), "),
        "{err}"
    );
    assert!(
        lines.iter().all(|l| l.contains("episodes/s, ETA ")),
        "{err}"
    );
    // A resumed sweep reports only the tenths it reaches itself.
    let rows = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let half: String = rows
        .lines()
        .take(1 + 160)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(out.join("runs.csv"), half).unwrap();
    std::fs::remove_file(out.join("runs.parquet")).unwrap();
    let provenance = std::fs::read_to_string(out.join("provenance.json")).unwrap();
    std::fs::write(
        out.join("provenance.json"),
        provenance
            .replace("\"complete\": true", "\"complete\": false")
            .replace("\"written\": 300", "\"written\": 160"),
    )
    .unwrap();
    let o = bugnav(&["sweep", &study, "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert_eq!(lines.len(), 5, "{err}");
    assert!(
        lines[0].starts_with("progress: 180/300 episodes (60 %), "),
        "{err}"
    );
}
