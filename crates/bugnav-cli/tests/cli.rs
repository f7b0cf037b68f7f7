//! End-to-end tests of the `bugnav` program: outputs, determinism, and errors.

mod common;

use common::*;

#[test]
fn run_writes_trajectory_summary_and_picture_identically_twice() {
    let (a, b) = (tmp("a"), tmp("b"));
    for out in [&a, &b] {
        let o = bugnav(&[
            "run",
            "--map",
            &repo("examples/maps/mirrored_g.toml"),
            "--algo",
            "wf",
            "--seed",
            "3",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let line = String::from_utf8_lossy(&o.stdout);
        assert_eq!(line.lines().count(), 1, "one-line outcome expected: {line}");
        assert!(line.contains("time_limit"), "{line}");
    }
    for f in ["trajectory.csv", "summary.json", "run.svg"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(!x.is_empty(), "{f} is empty");
        assert!(x == y, "{f} differs between two identical runs");
    }
    let csv = std::fs::read_to_string(a.join("trajectory.csv")).unwrap();
    assert!(csv.starts_with("tick,time_s,x,y,heading,est_x,est_y,range,state,events,"));
    assert_eq!(csv.lines().count(), 1 + 3001);
    let summary = summary(&a);
    assert_eq!(summary["outcome"], "time_limit");
    assert_eq!(summary["algorithm"], "wf");
    assert_eq!(summary["ticks"], 3000);
    assert!(
        std::fs::read_to_string(a.join("run.svg"))
            .unwrap()
            .contains("<polyline")
    );
}

#[test]
fn algos_lists_each_behaviour_on_one_line() {
    let o = bugnav(&["algos"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.lines().any(|l| l.starts_with("wf ")), "{text}");
}

#[test]
fn unknown_algo_lists_the_valid_names() {
    let o = bugnav(&[
        "run",
        "--map",
        &repo("examples/maps/room_box.toml"),
        "--algo",
        "bug9",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("unknown algorithm 'bug9'") && err.contains("valid names: wf"),
        "{err}"
    );
}

/// The Rust binary runs no Python: a Python controller's name says where it runs.
#[test]
fn a_python_controller_name_points_to_the_python_package() {
    let o = bugnav(&[
        "run",
        "--map",
        &repo("examples/maps/room_box.toml"),
        "--algo",
        "py:mybugs:Bug0",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.contains("unknown algorithm 'py:mybugs:Bug0'")
            && first.contains("Python package")
            && first.contains("docs/python.md"),
        "{err}"
    );
}

/// Writes `text` as a map file and runs `bugnav run` on it; returns stderr.
fn run_bad_map(name: &str, text: &str) -> String {
    let dir = tmp(name);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = bugnav(&[
        "run",
        "--map",
        path.to_str().unwrap(),
        "--algo",
        "wf",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{name}: expected exit 1");
    assert!(!out.exists(), "{name}: output written for a bad map");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{name}: not one line: {err}"
    );
    assert!(
        err.contains(path.to_str().unwrap()),
        "{name}: file not named: {err}"
    );
    assert!(!err.contains("panicked"), "{name}: {err}");
    err
}

const GOOD: &str = r#"
[arena]
min = [-5.0, -5.0]
max = [5.0, 5.0]
[start]
position = [-4.0, -4.0]
[target]
position = [4.0, 4.0]
[[walls]]
type = "box"
center = [0.0, 0.0]
size = [1.0, 1.0]
"#;

#[test]
fn malformed_and_inconsistent_maps_give_one_line_errors() {
    let cases = [
        (
            "syntax",
            GOOD.replace("max = [5.0, 5.0]", "max = [5.0, 5.0"),
            "line 5, column 1: missing comma",
        ),
        (
            "start_in_wall",
            GOOD.replace("[-4.0, -4.0]", "[0.1, 0.2]"),
            "start (0.1, 0.2) is inside",
        ),
        (
            "nan",
            GOOD.replace("size = [1.0, 1.0]", "size = [nan, 1.0]"),
            "finite",
        ),
        (
            "negative_size",
            GOOD.replace("size = [1.0, 1.0]", "size = [-1.0, 1.0]"),
            "size must be positive",
        ),
        (
            "negative_arena",
            GOOD.replace("max = [5.0, 5.0]", "max = [-6.0, 5.0]"),
            "must exceed min",
        ),
        (
            "unknown_key",
            GOOD.replace("[start]", "[start]\nheadng = 1.0"),
            "unknown field `headng`",
        ),
        (
            "missing_target",
            GOOD.replace("[target]\nposition = [4.0, 4.0]", ""),
            "missing field `target`",
        ),
        (
            "target_outside",
            GOOD.replace("[4.0, 4.0]", "[40.0, 4.0]"),
            "not inside the arena",
        ),
    ];
    for (name, text, expect) in cases {
        let err = run_bad_map(name, &text);
        assert!(
            err.contains(expect),
            "{name}: expected '{expect}' in: {err}"
        );
    }
    // A file that does not exist, and one that is not text.
    let o = bugnav(&["run", "--map", "/no/such/map.toml", "--algo", "wf"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/such/map.toml: cannot read"));
    let err = run_bad_map("binary", "\u{0}\u{1}\u{2}garbage");
    assert!(err.contains("line 1"), "{err}");
}

#[test]
fn impossible_parameters_are_rejected_by_flag() {
    let o = bugnav(&[
        "run",
        "--map",
        &repo("examples/maps/room_box.toml"),
        "--algo",
        "wf",
        "--time-limit",
        "-3",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--time-limit") && err.contains("positive"),
        "{err}"
    );
}

#[test]
fn every_bug_runs_from_the_cli_and_marks_hits_and_leaves() {
    for algo in ["com", "com1", "bug2", "alg1", "alg2", "wf"] {
        let out = tmp(&format!("algo-{algo}"));
        let o = bugnav(&[
            "run",
            "--map",
            &repo("examples/maps/one_wall.toml"),
            "--algo",
            algo,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{algo}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = summary(&out);
        let svg = std::fs::read_to_string(out.join("run.svg")).unwrap();
        let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        if algo == "wf" {
            assert_eq!(summary["hits"], 0);
            continue;
        }
        assert_eq!(summary["outcome"], "reached_goal", "{algo}");
        assert!(
            summary["hits"].as_u64().unwrap() >= 1 && summary["leaves"].as_u64().unwrap() >= 1,
            "{algo}"
        );
        assert!(
            svg.contains("hit point at t =") && svg.contains("leave point at t ="),
            "{algo}: markers missing"
        );
        assert!(
            csv.contains(",hit,") && csv.contains(",leave,"),
            "{algo}: events missing in trajectory.csv"
        );
    }
}

#[test]
fn recognition_flags_reach_alg2_and_bad_probabilities_are_refused() {
    let out = tmp("fp");
    let o = bugnav(&[
        "run",
        "--map",
        &repo("examples/maps/one_wall.toml"),
        "--algo",
        "alg2",
        "--false-positive",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let summary = summary(&out);
    assert!(summary["reversals"].as_u64().unwrap() >= 1);
    assert!(
        std::fs::read_to_string(out.join("run.svg"))
            .unwrap()
            .contains("reversal point")
    );
    let o = bugnav(&[
        "run",
        "--map",
        &repo("examples/maps/one_wall.toml"),
        "--algo",
        "alg2",
        "--false-negative",
        "1.5",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--false-negative") && err.contains("probability"),
        "{err}"
    );
}

#[test]
fn a_sensor_the_behaviour_cannot_use_is_a_one_line_error() {
    let map = repo("examples/maps/one_wall.toml");
    let o = bugnav(&[
        "run",
        "--map",
        &map,
        "--algo",
        "tangentbug",
        "--sensor",
        "wedge",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--sensor") && err.contains("omnidirectional") && err.lines().count() == 1,
        "{err}"
    );
    let o = bugnav(&["run", "--map", &map, "--algo", "alg2", "--sensor", "omni:3"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown sensor 'omni:3'"));
}

#[test]
fn a_study_names_the_experiment_whose_sensor_an_algorithm_cannot_use() {
    let dir = tmp("sensor-study");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.toml");
    std::fs::write(
        &path,
        "name = \"s\"\n[[experiment]]\nname = \"e\"\nalgorithms = [\"alg2\", \"wedgebug\"]\n\
         sensor = \"omni\"\nenvironments = { generated = 1 }\n",
    )
    .unwrap();
    let o = bugnav(&[
        "sweep",
        path.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("sensor") && err.contains("wedgebug"), "{err}");
    assert!(!dir.join("out").join("runs.csv").exists());
}
