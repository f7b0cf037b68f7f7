//! Nothing lost, nothing silently wrong: one writer per folder, resumes that notice
//! changed inputs, relative folders, names as data, limits, checking before writing,
//! complete folders refused, and episodes with no A* path counted.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use bugnav_study::folder::FolderLock;
use common::*;

/// The one-line error of a failed command.
fn fails(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        !o.status.success(),
        "expected a failure; stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    err
}

/// Every file in `dir` with the hash of its content (the lock file aside: it holds the
/// PID of whoever locked last), to show that a refused command touched nothing.
fn snapshot(dir: &Path) -> Vec<(String, u64)> {
    let mut v: Vec<(String, u64)> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.map(|e| e.unwrap())
                .filter(|e| e.file_name() != ".bugnav.lock")
                .map(|e| {
                    let bytes = std::fs::read(e.path()).unwrap_or_default();
                    let name = e.file_name().to_string_lossy().into_owned();
                    (name, bugnav_sim::seeds::fnv1a(&bytes))
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// A study of a few short episodes in a folder of two maps, written into `root`; `name`
/// is the study's name as a TOML basic string's content (escapes allowed).
fn folder_study(root: &Path, name: &str) -> PathBuf {
    let maps = root.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    for m in ["one_wall.toml", "room_box.toml"] {
        std::fs::copy(repo(&format!("examples/maps/{m}")), maps.join(m)).unwrap();
    }
    let study = root.join("study.toml");
    std::fs::write(
        &study,
        format!(
            "name = \"{name}\"\nseed = 2\ntime_limit = 30.0\n\n[[experiment]]\nname = \"maps\"\nalgorithms = [\"com1\", \"alg2\"]\nenvironments = {{ folder = \"maps\" }}\nnoise = {{ odometry_sigma = [0.0, 0.05] }}\n"
        ),
    )
    .unwrap();
    study
}

fn sweep(study: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
    ];
    args.extend(extra);
    bugnav(&args)
}

/// Runs `bugnav args` killed (by strace) at its `when`-th write.
fn killed_at_write(args: &[&str], when: usize) {
    let status = Command::new("strace")
        .args(["-f", "-qq", "-o", "/dev/null", "-e", "trace=write", "-e"])
        .arg(format!("inject=write:signal=SIGKILL:when={when}"))
        .arg(env!("CARGO_BIN_EXE_bugnav"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("strace runs (apt-get install strace; .ci/run installs it)");
    assert!(!status.success(), "not killed");
}

#[test]
fn a_locked_folder_is_refused_by_sweep_merge_and_report_and_left_untouched() {
    let root = tmp("locked");
    let study = folder_study(&root, "locked");
    let out = root.join("out");
    ok(&sweep(&study, &out, &[]));
    let before = snapshot(&out);
    let held = FolderLock::acquire(&out, "--out").unwrap();
    let pid = format!("PID {}", std::process::id());
    for o in [
        sweep(&study, &out, &["--force"]),
        bugnav(&[
            "merge",
            "--out",
            out.to_str().unwrap(),
            out.to_str().unwrap(),
        ]),
        bugnav(&["report", out.to_str().unwrap(), "--no-trajectories"]),
    ] {
        let err = fails(&o);
        assert!(
            err.contains(&pid) && err.contains(out.to_str().unwrap()),
            "{err}"
        );
    }
    assert_eq!(
        snapshot(&out),
        before,
        "a refused command touched the folder"
    );
    drop(held);
    ok(&bugnav(&[
        "report",
        out.to_str().unwrap(),
        "--no-trajectories",
    ]));
}

#[test]
fn a_complete_folder_is_refused_and_force_runs_it_again() {
    let root = tmp("complete");
    let study = folder_study(&root, "complete");
    let out = root.join("out");
    ok(&sweep(&study, &out, &[]));
    let before = std::fs::read(out.join("runs.csv")).unwrap();
    let err = fails(&sweep(&study, &out, &[]));
    assert!(err.contains("already holds the complete results"), "{err}");
    // A job array's task that runs again: nothing to do, nothing touched.
    let snap = snapshot(&out);
    let text = ok(&sweep(&study, &out, &["--if-incomplete"]));
    assert!(
        text.contains("resumed: 8 episodes were already on disk"),
        "{text}"
    );
    assert_eq!(snapshot(&out), snap);
    // ... but not when the maps changed.
    let map = root.join("maps/one_wall.toml");
    std::fs::write(
        &map,
        std::fs::read_to_string(&map)
            .unwrap()
            .replace("5.0, 0.2", "5.5, 0.2"),
    )
    .unwrap();
    let err = fails(&sweep(&study, &out, &["--if-incomplete"]));
    assert!(err.contains("one_wall.toml changed"), "{err}");
    std::fs::copy(repo("examples/maps/one_wall.toml"), &map).unwrap();
    ok(&sweep(&study, &out, &["--force"]));
    assert_eq!(std::fs::read(out.join("runs.csv")).unwrap(), before);
}

#[test]
fn resuming_after_a_map_was_edited_is_refused_naming_the_map() {
    let root = tmp("edited");
    let study = folder_study(&root, "edited");
    let out = root.join("out");
    killed_at_write(
        &[
            "sweep",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
        ],
        5,
    );
    assert!(out.join("runs.csv.part").exists());
    let map = root.join("maps/room_box.toml");
    let text = std::fs::read_to_string(&map).unwrap();
    std::fs::write(&map, text.replace("[3.0, 2.0]", "[3.0, 2.5]")).unwrap();
    let before = snapshot(&out);
    let err = fails(&sweep(&study, &out, &[]));
    assert!(err.contains("room_box.toml changed"), "{err}");
    assert_eq!(
        snapshot(&out),
        before,
        "the refused resume touched the folder"
    );
    // With --force the results of the old map are discarded and the sweep runs anew.
    ok(&sweep(&study, &out, &["--force"]));
    let fresh = root.join("fresh");
    ok(&sweep(&study, &fresh, &[]));
    assert_eq!(
        std::fs::read(out.join("runs.csv")).unwrap(),
        std::fs::read(fresh.join("runs.csv")).unwrap()
    );
}

#[test]
fn relative_folders_resolve_against_the_study_file_for_report_and_rerun() {
    let root = tmp("relative");
    let study = folder_study(&root.join("study"), "relative");
    let out = root.join("elsewhere/results");
    ok(&sweep(&study, &out, &[]));
    ok(&bugnav(&[
        "report",
        out.to_str().unwrap(),
        "--no-trajectories",
    ]));
    let text = ok(&bugnav(&[
        "run",
        "--from",
        out.to_str().unwrap(),
        "--episode",
        "5",
        "--out",
        root.join("one").to_str().unwrap(),
    ]));
    assert!(text.contains("reproduced exactly"), "{text}");
}

#[test]
fn any_unicode_name_round_trips_and_control_characters_are_refused() {
    let root = tmp("names");
    let name = r#"a\\b \"quoted\", comma; ünïcode ✓ <b>"#;
    let study = folder_study(&root, name);
    let out = root.join("out");
    ok(&sweep(&study, &out, &[]));
    let expected = "a\\b \"quoted\", comma; ünïcode ✓ <b>";
    let p: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("provenance.json")).unwrap()).unwrap();
    assert_eq!(p["study"], expected);
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(
        csv.lines()
            .nth(1)
            .unwrap()
            .starts_with("\"a\\b \"\"quoted\"\", comma; ünïcode ✓ <b>\",")
    );
    // Shards, merge, report and re-run read it back.
    let mut shards = Vec::new();
    for k in 1..=2 {
        let d = root.join(format!("shard{k}"));
        ok(&sweep(&study, &d, &["--shard", &format!("{k}/2")]));
        shards.push(d);
    }
    let merged = root.join("merged");
    ok(&bugnav(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
    ]));
    for f in ["runs.csv", "runs.parquet", "provenance.json"] {
        assert_eq!(
            std::fs::read(merged.join(f)).unwrap(),
            std::fs::read(out.join(f)).unwrap(),
            "{f}"
        );
    }
    ok(&bugnav(&[
        "report",
        out.to_str().unwrap(),
        "--no-trajectories",
    ]));
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    assert!(
        html.contains("ünïcode ✓ &lt;b&gt;"),
        "the name is not escaped in the page"
    );
    let one = root.join("one");
    let text = ok(&bugnav(&[
        "run",
        "--from",
        out.to_str().unwrap(),
        "--episode",
        "3",
        "--out",
        one.to_str().unwrap(),
    ]));
    assert!(text.contains("reproduced exactly"), "{text}");
    // Control characters: refused at parse time, nothing written.
    for bad in [r"tab\there", r"new\nline", r"bell\u0007"] {
        let r = root.join(format!("bad-{}", bad.len()));
        let s = folder_study(&r, bad);
        let o = r.join("out");
        let err = fails(&sweep(&s, &o, &[]));
        assert!(err.contains("control character"), "{err}");
        assert!(!o.exists(), "{err}: the output folder was created");
    }
    let r = root.join("bad-file");
    let s = folder_study(&r, "ok");
    std::fs::copy(r.join("maps/one_wall.toml"), r.join("maps/new\nline.toml")).unwrap();
    let err = fails(&sweep(&s, &r.join("out"), &[]));
    assert!(err.contains("control character"), "{err}");
}

#[test]
fn studies_are_checked_before_the_first_byte_is_written() {
    let root = tmp("checked");
    // A folder holding a .yaml that is not a map.
    let study = folder_study(&root.join("a"), "checked");
    std::fs::write(root.join("a/maps/notes.yaml"), "just: some notes\n").unwrap();
    let out = root.join("a/out");
    let err = fails(&sweep(&study, &out, &[]));
    assert!(err.contains("notes.yaml"), "{err}");
    assert!(
        !out.exists(),
        "--out was created before the study was checked"
    );
    // Generator settings that pass their range checks but give no connected layout.
    let g = root.join("gen.toml");
    std::fs::write(
        &g,
        "name = \"gen\"\n[[experiment]]\nname = \"x\"\nalgorithms = [\"com1\"]\nenvironments = { generated = 2, generator = { corridor_density = 0.0001 } }\n",
    )
    .unwrap();
    let out = root.join("gen-out");
    let err = fails(&sweep(&g, &out, &[]));
    assert!(err.contains("no connected layout"), "{err}");
    assert!(
        !out.exists(),
        "--out was created before the environments were made"
    );
    // Limits: every one refused at once, with one line naming the key and the limit.
    let cases = [
        (
            "noise = { odometry_sigma = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9], distance_sigma = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], range_sigma = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9], range_dropout = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9], false_positive = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9], false_negative = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] }",
            "noise",
            "100000",
        ),
        (
            "environments = { generated = 4000000000 }\nnoise = {}",
            "episodes",
            "10000000",
        ),
    ];
    for (k, (experiment_body, key, limit)) in cases.iter().enumerate() {
        let dir = root.join(format!("limit{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        let s = dir.join("s.toml");
        let body = if experiment_body.starts_with("environments") {
            experiment_body.to_string()
        } else {
            format!("environments = {{ generated = 1 }}\n{experiment_body}")
        };
        std::fs::write(
            &s,
            format!("name = \"limits\"\n[[experiment]]\nname = \"x\"\nalgorithms = [\"com1\", \"alg2\", \"bug2\"]\n{body}\n"),
        )
        .unwrap();
        let err = fails(&sweep(&s, &dir.join("out"), &[]));
        assert!(err.contains(key) && err.contains(limit), "{err}");
        assert!(!dir.join("out").exists());
    }
    for (top, key) in [
        ("time_limit = 1e9", "time_limit"),
        ("[astar]\nresolution = 5e-324", "astar"),
    ] {
        let dir = root.join(format!("top-{key}"));
        std::fs::create_dir_all(&dir).unwrap();
        let s = dir.join("s.toml");
        std::fs::write(
            &s,
            format!("name = \"limits\"\n{top}\n[[experiment]]\nname = \"x\"\nalgorithms = [\"com1\"]\nenvironments = {{ generated = 1 }}\n"),
        )
        .unwrap();
        let err = fails(&sweep(&s, &dir.join("out"), &[]));
        assert!(err.contains(key), "{err}");
        assert!(!dir.join("out").exists());
    }
    // Threads: capped at a multiple of the cores, huge counts refused at once.
    for jobs in ["100000", "18446744073709551615"] {
        let out = root.join("jobs");
        let o = bugnav(&[
            "sweep",
            &repo("examples/studies/smoke.toml"),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            jobs,
        ]);
        let err = fails(&o);
        assert!(err.contains("--jobs") && err.contains("per core"), "{err}");
        assert!(!out.exists());
    }
}

#[test]
fn episodes_with_no_astar_path_are_counted_in_the_summary_and_the_report() {
    let root = tmp("no-path");
    let maps = root.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    std::fs::copy(
        repo("examples/maps/one_wall.toml"),
        maps.join("one_wall.toml"),
    )
    .unwrap();
    // A wall from edge to edge: start and target apart.
    std::fs::write(
        maps.join("split.toml"),
        "name = \"split\"\n[arena]\nmin = [-3.0, -3.0]\nmax = [3.0, 3.0]\n[start]\nposition = [-2.0, -2.0]\n[target]\nposition = [2.0, 2.0]\n[[walls]]\ntype = \"box\"\ncenter = [0.0, 0.0]\nsize = [0.2, 6.0]\n",
    )
    .unwrap();
    let study = root.join("study.toml");
    std::fs::write(
        &study,
        "name = \"no path\"\ntime_limit = 10.0\n[[experiment]]\nname = \"x\"\nalgorithms = [\"com1\", \"alg2\"]\nenvironments = { folder = \"maps\" }\n",
    )
    .unwrap();
    let out = root.join("out");
    let text = ok(&sweep(&study, &out, &[]));
    assert!(
        text.contains("no A* path: 2 episodes in 1 environments"),
        "{text}"
    );
    ok(&bugnav(&[
        "report",
        out.to_str().unwrap(),
        "--no-trajectories",
    ]));
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    assert!(
        html.contains("id=\"no-astar-path\">2 episodes in 1 environments"),
        "no note in the report"
    );
}

#[test]
fn a_worker_thread_that_cannot_start_is_a_one_line_error() {
    // Thread stacks of 1 GiB under a 2 GiB address-space limit: the threads cannot start.
    let out = tmp("threads");
    let o = Command::new("prlimit")
        .arg(format!("--as={}", 2u64 << 30))
        .arg(env!("CARGO_BIN_EXE_bugnav"))
        .args(["sweep", &repo("examples/studies/smoke.toml"), "--out"])
        .arg(&out)
        .args(["--jobs", "2"])
        .env("RUST_MIN_STACK", (1u64 << 30).to_string())
        .output()
        .expect("prlimit (util-linux) runs");
    let err = fails(&o);
    assert!(
        err.contains("--jobs: cannot start a worker thread"),
        "{err}"
    );
    assert!(!out.exists(), "{err}: the output folder was created");
}
