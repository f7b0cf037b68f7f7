//! Study files, the sweep runner and its files (issue 5).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use bugnav_study::presets;
use bugnav_study::runner::{RunOptions, Shard, run_study};
use bugnav_study::study::Study;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bugnav-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn study(text: &str) -> Result<Study, String> {
    Study::from_toml(text, "test.toml", Path::new(".")).map_err(|e| e.to_string())
}

const SMALL: &str = r#"
name = "small"
seed = 3
time_limit = 30.0
[[experiment]]
name = "a"
algorithms = ["bug2", "alg2"]
environments = { generated = 3 }
noise = { odometry_sigma = [0.0, 0.1], distance_sigma = [0.0, 1.0] }
trials = 2
"#;

fn run(
    s: &Study,
    out: &Path,
    jobs: usize,
    stop_after: Option<u64>,
) -> bugnav_study::runner::RunSummary {
    let stop = AtomicBool::new(false);
    let progress = |done: u64, _: u64| {
        if Some(done) == stop_after {
            stop.store(true, Ordering::SeqCst);
        }
    };
    run_study(
        s,
        out,
        &RunOptions {
            shard: Shard::WHOLE,
            force: false,
            if_incomplete: false,
            jobs,
            trajectories: None,
            stop: &stop,
            progress: &progress,
        },
    )
    .unwrap()
}

#[test]
fn bad_study_files_are_refused_naming_the_key_and_the_file() {
    let cases = [
        (
            SMALL.replace("trials = 2", "trials = 2\ntrails = 3"),
            "unknown field `trails`",
        ),
        (
            SMALL.replace(r#"["bug2", "alg2"]"#, "[]"),
            "algorithms: the list is empty",
        ),
        (
            SMALL.replace(
                "distance_sigma = [0.0, 1.0]",
                "distance_sigma = [0.0, -1.0]",
            ),
            "noise.distance_sigma",
        ),
        (
            SMALL.replace("\"alg2\"", "\"alg3\""),
            "unknown algorithm 'alg3'",
        ),
        (
            SMALL.replace("generated = 3", "generated = 0"),
            "environments.generated",
        ),
        (
            SMALL.replace("time_limit = 30.0", "time_limit = -1.0"),
            "time_limit",
        ),
        (
            SMALL.replace("odometry_sigma = [0.0, 0.1]", "false_positive = [1.5]"),
            "false_positive: must be a probability",
        ),
        (
            SMALL.replace("[[experiment]]", "[[experimnt]]"),
            "unknown field `experimnt`",
        ),
        (
            SMALL.replace("[[experiment]]", "[report]\nenv = 3\n\n[[experiment]]"),
            "report.env: 3 is out of range",
        ),
        (
            SMALL.replace(
                "[[experiment]]",
                "[report]\nenvironment = 1\n\n[[experiment]]",
            ),
            "unknown field `environment`",
        ),
        (
            SMALL.replace("[[experiment]]", "[report]\nenv = -1\n\n[[experiment]]"),
            "line 6, column 7: invalid value: integer `-1`, expected usize",
        ),
        (
            SMALL.replace(r#"["bug2", "alg2"]"#, r#"["all", "bug2"]"#),
            "algorithms: \"all\" stands for every behaviour and must be alone",
        ),
        (
            SMALL.replace(
                "[[experiment]]",
                "[report]\nbaseline = \"none\"\n\n[[experiment]]",
            ),
            "report.baseline: no experiment is named 'none'",
        ),
        (
            SMALL.replace(
                "[[experiment]]",
                "[report]\nbaseline = \"a\"\n\n[[experiment]]",
            ),
            "report.baseline: experiment 'a' must have one cell without noise (it has 4 cells)",
        ),
    ];
    for (text, expect) in cases {
        let e = study(&text).unwrap_err();
        assert!(
            e.starts_with("test.toml: ") && e.contains(expect),
            "expected '{expect}' in: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

#[test]
fn all_algorithms_are_those_that_read_the_experiments_noise() {
    let one = |noise: &str| {
        let text = format!(
            "name = \"s\"\n[[experiment]]\nname = \"e\"\nalgorithms = [\"all\"]\nenvironments = {{ generated = 1 }}\n{noise}"
        );
        let s = study(&text).unwrap();
        s.experiments[0]
            .algorithms
            .iter()
            .map(|a| a.name)
            .collect::<Vec<_>>()
    };
    let every: Vec<&str> = bugnav_sim::registry::ALGORITHMS
        .iter()
        .map(|a| a.name)
        .collect();
    assert_eq!(one(""), every);
    assert_eq!(one("noise = { odometry_sigma = [0.0] }"), every);
    assert_eq!(one("noise = { range_dropout = [0.1] }"), every);
    let drift = one("noise = { odometry_sigma = [0.0, 0.1] }");
    for absent in ["pledge", "random-walk", "ibug"] {
        assert!(!drift.contains(&absent), "{absent}");
    }
    assert_eq!(drift.len(), every.len() - 3);
    assert_eq!(
        one("noise = { false_positive = [0.001] }"),
        [
            "alg1",
            "alg2",
            "bug1",
            "bug2-original",
            "distbug",
            "rev1",
            "rev2"
        ]
    );
    // One cell that some algorithm reads is enough.
    let mixed = one("combinations = [{ odometry_sigma = 0.1 }, { range_sigma = 0.1 }]");
    assert_eq!(mixed, every);
    // With a sensor: those that can run on it.
    let ring = one("sensor = \"omni\"");
    assert_eq!(ring.len(), every.len() - 2);
    assert!(!ring.contains(&"wedgebug") && !ring.contains(&"tangentbug-look"));
    let wedge = one("sensor = \"wedge\"");
    for absent in ["tangentbug", "insertbug", "visbug21", "randombug"] {
        assert!(!wedge.contains(&absent), "{absent}");
    }
    assert_eq!(wedge.len(), every.len() - 4);
}

#[test]
fn a_survey_baseline_needs_the_same_maps_trials_and_sensors_in_its_conditions() {
    let base = "name = \"s\"\n[report]\nbaseline = \"p\"\n\
        [[experiment]]\nname = \"p\"\nalgorithms = [\"com\", \"bug2\"]\nenvironments = { generated = 3 }\n\
        [[experiment]]\nname = \"n\"\nalgorithms = [\"com\", \"bug2\"]\nenvironments = { generated = 3 }\n\
        noise = { range_sigma = [0.1] }\n";
    assert!(study(base).is_ok());
    for (change, what) in [
        (
            base.replacen("generated = 3 }\nnoise", "generated = 4 }\nnoise", 1),
            "environments",
        ),
        (base.replace("noise = {", "trials = 2\nnoise = {"), "trials"),
        (
            base.replace("noise = {", "sensor = \"omni\"\nnoise = {"),
            "sensors",
        ),
    ] {
        let e = study(&change).unwrap_err();
        assert!(
            e.contains(&format!(
                "report.baseline: experiment 'n' has other {what} than 'p'"
            )),
            "{what}: {e}"
        );
    }
    // An experiment that mixes two noises is no survey condition: not checked.
    let mixed = base.replace(
        "generated = 3 }\nnoise = { range_sigma = [0.1] }",
        "generated = 4 }\nnoise = { range_sigma = [0.1], odometry_sigma = [0.1] }",
    );
    assert!(study(&mixed).is_ok(), "{:?}", study(&mixed).err());
}

#[test]
fn the_survey_and_its_quick_version_share_every_setting_but_the_maps() {
    let (full, quick) = (
        presets::preset("survey").unwrap(),
        presets::preset("survey-quick").unwrap(),
    );
    assert_eq!(
        full.text,
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/studies/survey.toml"
        ))
        .unwrap()
    );
    assert_eq!(full.experiments.len(), quick.experiments.len());
    for (f, q) in full.experiments.iter().zip(&quick.experiments) {
        assert_eq!(f.name, q.name);
        assert_eq!(f.cells, q.cells);
        assert_eq!(f.environments.len(), 1000);
        assert_eq!(q.environments.len(), 100);
        let names = |e: &bugnav_study::study::Experiment| {
            e.algorithms.iter().map(|a| a.name).collect::<Vec<_>>()
        };
        assert_eq!(names(f), names(q));
    }
    assert_eq!(
        full.file
            .report
            .as_ref()
            .and_then(|r| r.baseline.as_deref()),
        Some("perfect")
    );
    assert_eq!(quick.file.report, full.file.report);
    assert_eq!(
        full.experiments[0].algorithms.len(),
        bugnav_sim::registry::ALGORITHMS.len()
    );
    assert_eq!(10 * quick.episodes(), full.episodes());
}

#[test]
fn the_report_table_picks_an_existing_environment() {
    let s = study(&SMALL.replace("[[experiment]]", "[report]\nenv = 2\n\n[[experiment]]")).unwrap();
    assert_eq!(s.file.report.map(|r| r.env), Some(2));
    assert_eq!(study(SMALL).unwrap().file.report, None);
}

#[test]
fn the_sweep_is_the_product_of_the_axes_in_a_stable_order() {
    let s = study(SMALL).unwrap();
    assert_eq!(s.episodes(), 3 * 4 * 2 * 2);
    // Ids enumerate (environment, cell, algorithm, trial) and back.
    let mut seen = std::collections::HashSet::new();
    for id in 0..s.episodes() {
        let k = s.episode(id).unwrap();
        assert_eq!(k.index, id);
        assert!(seen.insert((k.environment, k.cell, k.algorithm, k.trial)));
    }
    assert!(s.episode(s.episodes()).is_none());
    // Seeds depend on what the episode is, not where it is in the order: reordering the
    // algorithms keeps every episode's seeds.
    let swapped = study(&SMALL.replace(r#"["bug2", "alg2"]"#, r#"["alg2", "bug2"]"#)).unwrap();
    for id in 0..s.episodes() {
        let k = s.episode(id).unwrap();
        let mut k2 = k;
        k2.algorithm = 1 - k.algorithm;
        assert_eq!(s.seeds(&k), swapped.seeds(&k2));
    }
    // Different trials, algorithms or noise levels get different streams.
    let k0 = s.episode(0).unwrap();
    let k1 = s.episode(1).unwrap();
    assert_ne!(s.seeds(&k0), s.seeds(&k1));
}

#[test]
fn one_and_two_threads_write_identical_files_readable_as_parquet() {
    let s = study(SMALL).unwrap();
    let (a, b) = (tmp("jobs1"), tmp("jobs2"));
    let ra = run(&s, &a, 1, None);
    run(&s, &b, 2, None);
    for f in ["runs.csv", "runs.parquet", "study.toml", "provenance.json"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    assert_eq!(ra.written, s.episodes());
    let reader =
        ParquetRecordBatchReaderBuilder::try_new(File::open(a.join("runs.parquet")).unwrap())
            .unwrap()
            .build()
            .unwrap();
    let rows: usize = reader.map(|b| b.unwrap().num_rows()).sum();
    assert_eq!(rows as u64, s.episodes());
    let csv = std::fs::read_to_string(a.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64, 1 + s.episodes());
    // Noise makes a difference; the as-run length is the path plus the closest approach.
    for r in &ra.rows {
        assert!((r.length_m - (r.path_length_m + r.min_distance_m)).abs() < 1e-12);
        assert!((r.normalized_length - r.length_m / r.astar_m).abs() < 1e-12);
    }
    assert!(
        std::fs::read_to_string(a.join("provenance.json"))
            .unwrap()
            .contains("\"complete\": true")
    );
}

#[test]
fn a_stopped_sweep_leaves_valid_files_holding_a_prefix() {
    let s = study(SMALL).unwrap();
    let full = tmp("full");
    let all = run(&s, &full, 2, None);
    let part = tmp("part");
    let stopped = run(&s, &part, 2, Some(10));
    assert!(
        stopped.written >= 10 && stopped.written < s.episodes(),
        "{}",
        stopped.written
    );
    // The rows written are exactly the first ones of the full run.
    // (Compared as text: a combination cell's noise_level is NaN, and NaN != NaN.)
    let lines = |rows: &[bugnav_study::row::Row]| -> Vec<String> {
        rows.iter().map(bugnav_study::output::csv_line).collect()
    };
    assert_eq!(
        lines(&stopped.rows),
        lines(&all.rows[..stopped.written as usize])
    );
    let csv = std::fs::read_to_string(part.join("runs.csv")).unwrap();
    let full_csv = std::fs::read_to_string(full.join("runs.csv")).unwrap();
    assert!(full_csv.starts_with(&csv));
    let reader =
        ParquetRecordBatchReaderBuilder::try_new(File::open(part.join("runs.parquet")).unwrap())
            .unwrap()
            .build()
            .unwrap();
    assert_eq!(
        reader.map(|b| b.unwrap().num_rows()).sum::<usize>() as u64,
        stopped.written
    );
    assert!(
        std::fs::read_to_string(part.join("provenance.json"))
            .unwrap()
            .contains("\"complete\": false")
    );
    // Restarted, it resumes: the final files equal the uninterrupted run's.
    let resumed = run(&s, &part, 1, None);
    assert_eq!(resumed.resumed, stopped.written);
    for f in ["runs.csv", "runs.parquet", "study.toml", "provenance.json"] {
        assert!(
            std::fs::read(part.join(f)).unwrap() == std::fs::read(full.join(f)).unwrap(),
            "{f} differs after resuming"
        );
    }
    // Another study into the same folder is refused (unless forced).
    let other = study(&SMALL.replace("seed = 3", "seed = 4")).unwrap();
    let stop = AtomicBool::new(false);
    let mut opts = RunOptions {
        shard: Shard::WHOLE,
        force: false,
        if_incomplete: false,
        jobs: 1,
        trajectories: None,
        stop: &stop,
        progress: &|_, _| {},
    };
    let e = run_study(&other, &part, &opts).err().unwrap();
    assert!(e.to_string().contains("another study"), "{e}");
    opts.force = true;
    assert_eq!(run_study(&other, &part, &opts).unwrap().resumed, 0);
}

#[test]
fn trajectories_on_request() {
    let s = study(&SMALL.replace("generated = 3", "generated = 1")).unwrap();
    let out = tmp("traj");
    let stop = AtomicBool::new(false);
    run_study(
        &s,
        &out,
        &RunOptions {
            shard: Shard::WHOLE,
            force: false,
            if_incomplete: false,
            jobs: 2,
            trajectories: Some(bugnav_study::output::TrajectoryFormat::Csv),
            stop: &stop,
            progress: &|_, _| {},
        },
    )
    .unwrap();
    let n = std::fs::read_dir(out.join("trajectories")).unwrap().count() as u64;
    assert_eq!(n, s.episodes());
    let t = std::fs::read_to_string(out.join("trajectories/episode_000000.csv")).unwrap();
    assert!(t.starts_with("tick,time_s,x,y,"));
}

#[test]
fn the_presets_are_the_example_files_and_the_paper_protocol() {
    let paper = presets::preset("paper").unwrap();
    let file = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/studies/paper.toml"
    ))
    .unwrap();
    assert_eq!(paper.text, file);
    assert_eq!(paper.file.time_limit, 300.0);
    assert_eq!(paper.file.goal_radius, 1.0);
    let counts: Vec<usize> = paper
        .experiments
        .iter()
        .map(|e| e.environments.len())
        .collect();
    assert_eq!(counts, [200, 209, 100, 100, 100]);
    let smoke = presets::preset("smoke").unwrap();
    assert!(smoke.episodes() >= 200 && smoke.episodes() <= 1000);
    assert!(
        presets::preset("nope")
            .unwrap_err()
            .to_string()
            .contains("paper, smoke")
    );
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config { cases: 24, ..Default::default() })]
    /// Any row of a sweep is reproduced exactly by re-running its episode alone.
    #[test]
    fn re_running_an_episode_alone_reproduces_its_row(id in 0u64..48) {
        static SWEEP: std::sync::OnceLock<(Study, Vec<bugnav_study::row::Row>)> = std::sync::OnceLock::new();
        let (s, rows) = SWEEP.get_or_init(|| {
            let s = study(SMALL).unwrap();
            let rows = run(&s, &tmp("rerun-prop"), 2, None).rows;
            (s, rows)
        });
        let key = s.episode(id).unwrap();
        let (world, astar) = bugnav_study::runner::episode_environment(s, &key).unwrap();
        let (row, _) = bugnav_study::runner::run_one(s, &key, &world, astar, true);
        proptest::prop_assert_eq!(bugnav_study::output::csv_line(&row), bugnav_study::output::csv_line(&rows[id as usize]));
    }
}

#[test]
fn map_sets_add_disjoint_seed_sets_and_leave_the_first_set_as_it_was() {
    let one = study(SMALL).unwrap();
    let three = study(&format!("map_sets = 3\n{SMALL}")).unwrap();
    assert_eq!(three.episodes(), 3 * one.episodes());
    let e = &three.experiments[0].environments;
    assert_eq!(e.len(), 9);
    let names: Vec<String> = (0..9).map(|i| e.name(i)).collect();
    assert_eq!(
        names,
        [0, 1, 2, 1000, 1001, 1002, 2000, 2001, 2002].map(|s| format!("generated:{s}"))
    );
    assert_eq!(
        (0..9).map(|i| e.map_set(i)).collect::<Vec<_>>(),
        [0, 0, 0, 1, 1, 1, 2, 2, 2]
    );
    // Set 0 of the scaled study is the unscaled study, row for row (same seeds, same
    // environments); sets 1 and 2 run other maps.
    let (a, b) = (tmp("sets-one"), tmp("sets-three"));
    let ra = run(&one, &a, 2, None);
    let rb = run(&three, &b, 2, None);
    let line = |r: &bugnav_study::row::Row| {
        let mut r = r.clone();
        (r.episode, r.env_index) = (0, 0);
        bugnav_study::output::csv_line(&r)
    };
    let mut first: Vec<String> = rb
        .rows
        .iter()
        .filter(|r| r.env_index < 3)
        .map(line)
        .collect();
    let mut base: Vec<String> = ra.rows.iter().map(line).collect();
    first.sort();
    base.sort();
    assert_eq!(first, base);
    assert!(rb.rows.iter().any(|r| r.environment == "generated:2002"));
    for (text, message) in [
        (
            format!("map_sets = 0\n{SMALL}"),
            "map_sets: must be 1 to 1000, found 0",
        ),
        (
            format!(
                "map_sets = 2\n{}",
                SMALL.replace("{ generated = 3 }", "{ folder = \".\" }")
            ),
            "map_sets = 2 needs generated environments",
        ),
        (
            format!(
                "map_sets = 2\n{}",
                SMALL.replace("generated = 3", "generated = 1001")
            ),
            "at most 1000 environments per set",
        ),
    ] {
        let err = study(&text).unwrap_err();
        assert!(err.contains(message), "{err}");
    }
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}
