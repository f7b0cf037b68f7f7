//! Published results are a contract: the bytes of the smoke study's `runs.csv`,
//! `runs.parquet` and trajectories, and of `bugnav run`'s trajectory and picture for every
//! example map and behaviour, are pinned by hash. A change that is not meant to alter
//! behaviour must leave these hashes as they are; one that is meant to must say so and
//! update them (the failure prints the new values).
//!
//! History: first computed with the release build before the crash-safety work (issue
//! 10), which left them unchanged. Changed once on purpose, by the file-format work of
//! issue 11 (floats always with a decimal point, `time_s` as tick / rate, signed counts
//! and seeds in Parquet, the `noise_axis` and `noise_level` columns). That change was
//! checked to alter no simulated value: every number of the smoke study's 300 rows and
//! 300 trajectories read back equal (time_s within 1e-9 s, seeds equal as bits).
//! Changed a second time on purpose by issue 15: the simulator's sine, cosine, arc sine,
//! arc tangent and power come from the `libm` crate instead of the platform's maths
//! library, so that the browser's WebAssembly build computes the same episodes bit for
//! bit (docs/web.md, "The same episode"). That moves some poses in their last bits; no outcome or
//! tick count of the smoke study changed; of the paper's five experiments on five map
//! sets, 164 of 50 125 outcomes changed and no success rate by more than 1.0 point (the
//! README's tables were re-run).

mod common;

use std::path::Path;

use bugnav_sim::seeds::fnv1a;
use common::*;

/// FNV-1a of the files, in the order given (each followed by its name, so that moving
/// bytes between files changes the hash).
fn hash_files(files: &[std::path::PathBuf]) -> u64 {
    let mut bytes = Vec::new();
    for f in files {
        bytes.extend(std::fs::read(f).unwrap_or_else(|e| panic!("{}: {e}", f.display())));
        bytes.extend(f.file_name().unwrap().to_string_lossy().as_bytes());
    }
    fnv1a(&bytes)
}

fn sorted_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

#[test]
fn the_smoke_study_s_results_and_trajectories_are_unchanged() {
    smoke_study_pins(&[]);
}

/// The range scan casts with the CPU's fastest kernel (bugnav_sim::batch); the portable
/// one must give the same bytes. (On a CPU without AVX both runs use the portable one.)
#[test]
fn the_portable_cast_kernel_gives_the_same_results() {
    smoke_study_pins(&[("BUGNAV_SIMD", "portable")]);
    omni_study_pins(&[("BUGNAV_SIMD", "portable")]);
}

/// The results folder of `sweep STUDY --jobs 2 --trajectories` with `env` set.
fn pinned_sweep(study: &str, name: &str, env: &[(&str, &str)]) -> std::path::PathBuf {
    let out = tmp(&format!("{name}{}", env.len()));
    ok(&bugnav_with_env(
        &[
            "sweep",
            &repo(study),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "2",
            "--trajectories",
        ],
        env,
    ));
    out
}

fn smoke_study_pins(env: &[(&str, &str)]) {
    let out = pinned_sweep("examples/studies/smoke.toml", "pinned-smoke", env);
    let got = [
        hash_files(&[out.join("runs.csv")]),
        hash_files(&[out.join("runs.parquet")]),
        hash_files(&sorted_files(&out.join("trajectories"))),
    ];
    assert_eq!(
        got, PINNED_SMOKE,
        "the smoke study's runs.csv, runs.parquet or trajectories changed ({env:?}): {got:#018x?}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// The report's statistics are results too: the smoke study's tables (success rates,
/// lengths, the bootstrap tests' p-values, the regressions), pinned by hash. Taken on
/// 2026-12-22 with the report's bootstrap as first written (one draw and one resample at
/// a time), before its draws went eight at a time and its sums side by side: the same
/// bytes since, on one thread or many.
#[test]
fn the_smoke_study_s_report_tables_are_unchanged() {
    let out = pinned_sweep("examples/studies/smoke.toml", "pinned-report", &[]);
    for jobs in ["1", "2"] {
        ok(&bugnav(&[
            "report",
            out.to_str().unwrap(),
            "--resamples",
            "2000",
            "--no-trajectories",
            "--jobs",
            jobs,
        ]));
        let tables: Vec<_> = sorted_files(&out.join("report/tables"))
            .into_iter()
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .collect();
        assert_eq!(tables.len(), 7, "{tables:?}");
        let got = hash_files(&tables);
        assert_eq!(
            got, PINNED_REPORT,
            "the smoke study's report tables changed (--jobs {jobs}): {got:#018x}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

const PINNED_REPORT: u64 = 0xc657_cd15_48c3_352d;

/// The behaviours and example maps whose runs are pinned: the paper's six and the maps
/// that existed when the pin was taken. Behaviours and maps added since have pins of
/// their own (or none), so that adding one never moves this hash.
const PINNED_ALGOS: [&str; 6] = ["wf", "com", "com1", "bug2", "alg1", "alg2"];
const PINNED_MAPS: [&str; 5] = [
    "com_trap.toml",
    "mirrored_g.toml",
    "one_wall.toml",
    "reversal.toml",
    "room_box.toml",
];

#[test]
fn every_example_run_s_trajectory_and_picture_are_unchanged() {
    let algos = ok(&bugnav(&["algos"]));
    let listed: Vec<&str> = algos
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    for a in PINNED_ALGOS {
        assert!(listed.contains(&a), "{a} is no longer listed: {algos}");
    }
    let names = PINNED_ALGOS;
    let mut files = Vec::new();
    let root = tmp("pinned-runs");
    for map in PINNED_MAPS.map(|m| Path::new(&repo("examples/maps")).join(m)) {
        for algo in &names {
            let out = root.join(format!(
                "{}-{algo}",
                map.file_stem().unwrap().to_string_lossy()
            ));
            ok(&bugnav(&[
                "run",
                "--map",
                map.to_str().unwrap(),
                "--algo",
                algo,
                "--out",
                out.to_str().unwrap(),
                // The columns pinned before the ray columns existed (a test in cli.rs
                // shows the default file is this one with the ray columns added).
                "--no-rays",
            ]));
            files.push(out.join("trajectory.csv"));
            files.push(out.join("run.svg"));
        }
    }
    let got = hash_files(&files);
    assert_eq!(
        got, PINNED_RUNS,
        "a trajectory or picture of `bugnav run` changed: {got:#018x}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// The wedge-robot runs of every behaviour registered before the omnidirectional sensor
/// (issue 13) on every example map, except those [`PINNED_ALGOS`] x [`PINNED_MAPS`]
/// already pins: the survey's first bugs everywhere, the paper's six on the maps added
/// since. Taken from a release build of the commit before the sensor work, and again for
/// the move to `libm` (issue 15).
const PINNED_SURVEY_ALGOS: [&str; 15] = [
    "wf",
    "com",
    "com1",
    "bug2",
    "alg1",
    "alg2",
    "bug1",
    "bug2-original",
    "distbug",
    "rev1",
    "rev2",
    "pledge",
    "random-walk",
    "ibug",
    "sgba",
];

#[test]
fn every_other_wedge_robot_run_is_unchanged() {
    let root = tmp("pinned-wedge");
    let mut maps: Vec<_> = sorted_files(Path::new(&repo("examples/maps")));
    maps.retain(|m| m.extension().is_some_and(|e| e == "toml"));
    assert_eq!(maps.len(), 9, "the example maps changed: {maps:?}");
    let mut files = Vec::new();
    for map in &maps {
        let stem = map.file_name().unwrap().to_string_lossy().to_string();
        for algo in PINNED_SURVEY_ALGOS {
            if PINNED_ALGOS.contains(&algo) && PINNED_MAPS.contains(&stem.as_str()) {
                continue;
            }
            let out = root.join(format!("{stem}-{algo}"));
            ok(&bugnav(&[
                "run",
                "--map",
                map.to_str().unwrap(),
                "--algo",
                algo,
                "--seed",
                "7",
                "--out",
                out.to_str().unwrap(),
                // The columns pinned before the ray columns existed (a test in cli.rs
                // shows the default file is this one with the ray columns added).
                "--no-rays",
            ]));
            files.push(out.join("trajectory.csv"));
            files.push(out.join("run.svg"));
        }
    }
    assert_eq!(files.len(), 2 * (9 * 15 - 30));
    let got = hash_files(&files);
    assert_eq!(
        got, PINNED_WEDGE_RUNS,
        "a wedge-robot trajectory or picture of `bugnav run` changed: {got:#018x}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn the_range_bugs_runs_are_unchanged() {
    omni_study_pins(&[]);
}

fn omni_study_pins(env: &[(&str, &str)]) {
    let out = pinned_sweep(
        "crates/bugnav-cli/tests/data/omni_pin.toml",
        "pinned-omni",
        env,
    );
    let trajectories = sorted_files(&out.join("trajectories"));
    assert_eq!(trajectories.len(), (10 + 4) * 6 * 3 + 2 * 4);
    let got = [
        hash_files(&[out.join("runs.csv")]),
        hash_files(&trajectories),
    ];
    assert_eq!(
        got, PINNED_OMNI,
        "a range bug's result or trajectory changed ({env:?}): {got:#018x?}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// runs.csv and trajectories of `sweep tests/data/omni_pin.toml --trajectories`, taken
/// from a release build of the commit before the batched ring scan (issue 13), and
/// taken again for the move to `libm` (issue 15), and again when the decision scan's bins
/// went from millimetres to steps of 2 mm (to fit WedgeBug and TangentBug-look in the
/// state budget): 23 of the 260 rows change, all of them `tangentbug-look` and `wedgebug`
/// runs of the `wedge` experiment, one of those from success to time limit.
const PINNED_OMNI: [u64; 2] = [0xc679_5438_56c2_1c6d, 0xd83c_5430_68f0_139a];

/// trajectory.csv and run.svg of `run --map M --algo A --seed 7` over the pairs of
/// [`every_other_wedge_robot_run_is_unchanged`].
const PINNED_WEDGE_RUNS: u64 = 0x19b8_48f2_4bd5_69e6;

/// runs.csv, runs.parquet, trajectories of `sweep examples/studies/smoke.toml --trajectories`.
const PINNED_SMOKE: [u64; 3] = [
    0x208a_b414_edd3_a849,
    0x2c39_a1d6_9ab6_aca4,
    0xaba7_0588_0263_83e6,
];
/// trajectory.csv and run.svg of `run --map M --algo A` over examples/maps x `bugnav algos`.
const PINNED_RUNS: u64 = 0x9053_9ebe_697c_1912;
