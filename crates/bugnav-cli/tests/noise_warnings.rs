//! A noise setting the behaviour cannot sense is accepted with a warning on stderr, and
//! the run goes on (docs/as-run.md section 4.2).

mod common;

use common::*;

fn run(algo: &str, extra: &[&str], name: &str) -> (bool, String, String) {
    let out = tmp(name);
    let mut args = vec![
        "run",
        "--map",
        &*Box::leak(repo("examples/maps/one_wall.toml").into_boxed_str()),
        "--algo",
        algo,
        "--time-limit",
        "20",
        "--out",
        &*Box::leak(out.to_str().unwrap().to_string().into_boxed_str()),
    ];
    args.extend_from_slice(extra);
    let o = bugnav(&args);
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn run_warns_that_bug2_ignores_false_positives_and_carries_on() {
    let (ok, stdout, stderr) = run("bug2", &["--false-positive", "0.5"], "warn-bug2");
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains(
            "warning: bug2 ignores --false-positive (only alg1, alg2, bug1, bug2-original, distbug, rev1, rev2 use hit-point recognition)"
        ),
        "{stderr}"
    );
    assert_eq!(stderr.matches("warning:").count(), 1, "{stderr}");
    assert!(stdout.contains("bug2 in"), "{stdout}");
}

#[test]
fn run_warns_once_per_ignored_flag() {
    let (ok, _, stderr) = run(
        "wf",
        &["--false-positive", "0.1", "--false-negative", "0.2"],
        "warn-wf",
    );
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("warning: wf ignores --false-positive"),
        "{stderr}"
    );
    assert!(
        stderr.contains("warning: wf ignores --false-negative"),
        "{stderr}"
    );
    assert_eq!(stderr.matches("warning:").count(), 2, "{stderr}");
}

#[test]
fn no_warning_for_alg1_with_false_positives_nor_for_bug2_without() {
    for (algo, extra) in [
        ("alg1", &["--false-positive", "0.5"][..]),
        ("alg2", &["--false-negative", "0.5"][..]),
        ("bug2", &[][..]),
    ] {
        let (ok, _, stderr) = run(algo, extra, &format!("nowarn-{algo}"));
        assert!(ok, "{stderr}");
        assert!(!stderr.contains("warning"), "{algo}: {stderr}");
    }
}

#[test]
fn a_study_warns_once_per_experiment_algorithm_and_setting() {
    let dir = tmp("warn-study");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("study.toml");
    std::fs::write(
        &path,
        r#"
name = "warn"
seed = 1
time_limit = 5.0
[[experiment]]
name = "fp"
algorithms = ["bug2", "alg1", "com"]
environments = { generated = 1 }
noise = { false_positive = [0.0, 0.001, 0.002], distance_sigma = [0.0, 1.0] }
"#,
    )
    .unwrap();
    let out = dir.join("out");
    let o = bugnav(&[
        "sweep",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(
        warnings,
        [
            "warning: experiment 'fp': bug2 ignores false_positive (only alg1, alg2, bug1, bug2-original, distbug, rev1, rev2 use hit-point recognition)",
            "warning: experiment 'fp': com ignores false_positive (only alg1, alg2, bug1, bug2-original, distbug, rev1, rev2 use hit-point recognition)",
            "warning: experiment 'fp': com ignores distance_sigma (only com1, bug2, alg1, alg2, bug1, bug2-original, distbug, rev1, rev2, ibug, tangentbug, tangentbug-look, wedgebug, insertbug, visbug21, randombug, cautiousbug, fuzzybug use the distance to the target)",
        ],
        "{stderr}"
    );
    assert!(out.join("runs.csv").exists());
}
