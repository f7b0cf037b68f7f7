//! Mutation fuzzing of results folders: a complete sweep's files (`study.toml`,
//! `provenance.json`, `runs.csv`, `runs.parquet`) are mutated (bytes flipped, cut and
//! inserted, lines repeated or dropped, numbers replaced, files emptied, removed,
//! swapped, and `runs.csv` turned into the `runs.csv.part` of an interrupted sweep), and
//! then the folder is resumed (`run_study`), merged with a good shard, or reported on.
//! Every input ends in a result or a one-line error (no panic, abort or hang; see
//! `fuzzing/` for the harness), and an accepted resume or merge leaves every episode of
//! the study, in order.

mod fuzzing;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use bugnav_report::report::{ReportOptions, write_report};
use bugnav_study::merge::merge;
use bugnav_study::output::read_rows;
use bugnav_study::runner::{RunOptions, Shard, run_study};
use bugnav_study::study::Study;
use fuzzing::{Campaign, InputFiles, Rng, Verdict, mutate, repo_file};

/// Four short episodes in one example map.
const STUDY: &str = "name = \"fuzz\"\nseed = 9\ntime_limit = 5.0\n\n[[experiment]]\nname = \"x\"\nalgorithms = [\"com1\", \"alg2\"]\nenvironments = { folder = \"maps\" }\nnoise = { odometry_sigma = [0.0, 0.05] }\n";

/// The files of a results folder that inputs are made of.
const FILES: [&str; 4] = ["study.toml", "provenance.json", "runs.csv", "runs.parquet"];

const DICTIONARY: &[&str] = &[
    "  \"complete\": true,\n",
    "  \"complete\": false,\n",
    "  \"shard\": \"1/2\",\n",
    "  \"written\": 18446744073709551615,\n",
    "  \"inputs\": [],\n",
    "  \"study_dir\": \"/dev\",\n",
    "fuzz,x,0,one_wall.toml,0,com1,0,0,0,0,0,0,0,0,0,1,2,reached_goal,true,r,1,2,3,4,5,NaN,1,2,3,4,5,6,7\n",
    "\"a\"\"b\",",
    "name = \"other\"\n",
];

/// A per-process scratch root: the maps, the complete reference folder and the second
/// shard, made once.
struct Fixture {
    root: PathBuf,
    study: Study,
    reference: PathBuf,
    shard2: PathBuf,
    corpus: Vec<Vec<u8>>,
}

static FIXTURE: OnceLock<Fixture> = OnceLock::new();

fn fixture() -> &'static Fixture {
    FIXTURE.get_or_init(|| {
        let shm = Path::new("/dev/shm");
        let base = if shm.is_dir() {
            shm.to_path_buf()
        } else {
            std::env::temp_dir()
        };
        let root = base.join(format!("bugnav-fuzz-results-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("maps")).unwrap();
        std::fs::copy(
            repo_file("examples/maps/one_wall.toml"),
            root.join("maps/one_wall.toml"),
        )
        .unwrap();
        let study = Study::from_toml(STUDY, "fuzz study", &root).unwrap();
        let reference = root.join("reference");
        run_study(&study, &reference, &options(Shard::WHOLE)).unwrap();
        let shard2 = root.join("shard2");
        run_study(&study, &shard2, &options(Shard { index: 2, count: 2 })).unwrap();
        let shard1 = root.join("shard1");
        run_study(&study, &shard1, &options(Shard { index: 1, count: 2 })).unwrap();
        let corpus = [&reference, &shard1]
            .iter()
            .flat_map(|d| FILES.iter().map(|f| std::fs::read(d.join(f)).unwrap()))
            .collect();
        Fixture {
            root,
            study,
            reference,
            shard2,
            corpus,
        }
    })
}

fn options(shard: Shard) -> RunOptions<'static> {
    static STOP: AtomicBool = AtomicBool::new(false);
    RunOptions {
        jobs: 1,
        shard,
        force: false,
        if_incomplete: false,
        trajectories: None,
        stop: &STOP,
        progress: &|_, _| {},
    }
}

/// What input `index` does with its folder.
enum Operation {
    Resume,
    Merge,
    Report,
}

fn operation(index: u64) -> Operation {
    match index % 10 {
        0..=6 => Operation::Resume,
        7 | 8 => Operation::Merge,
        _ => Operation::Report,
    }
}

fn input(rng: &mut Rng, index: u64) -> InputFiles {
    let f = fixture();
    // Resumes and reports start from the whole sweep, merges from its first shard.
    let source = match operation(index) {
        Operation::Merge => f.root.join("shard1"),
        _ => f.reference.clone(),
    };
    let mut files: Vec<(String, Vec<u8>)> = FILES
        .iter()
        .map(|n| (n.to_string(), std::fs::read(source.join(n)).unwrap()))
        .collect();
    if rng.one_in(2) {
        files[2].0 = "runs.csv.part".into(); // an interrupted sweep
    }
    for _ in 0..=rng.below(3) {
        let k = rng.below(files.len());
        match rng.below(12) {
            0 => {
                files.remove(k);
                if files.is_empty() {
                    break;
                }
            }
            1 => {
                let other = files[rng.below(files.len())].1.clone();
                files[k].1 = other;
            }
            _ => mutate(rng, &mut files[k].1, &f.corpus, DICTIONARY),
        }
    }
    files
}

/// Every episode of the study, in order, in the folder's `runs.csv`.
fn complete(dir: &Path, total: u64) -> Result<(), String> {
    let (rows, dropped) = read_rows(&dir.join("runs.csv")).map_err(|e| e.to_string())?;
    let ids: Vec<u64> = rows.iter().map(|r| r.episode).collect();
    if dropped || ids != (0..total).collect::<Vec<_>>() {
        return Err(format!("accepted, but runs.csv holds episodes {ids:?}"));
    }
    Ok(())
}

fn check(dir: &Path, index: u64) -> Verdict {
    let f = fixture();
    let total = f.study.episodes();
    let (result, what) = match operation(index) {
        Operation::Resume => (
            run_study(&f.study, dir, &options(Shard::WHOLE))
                .map(|_| ())
                .map_err(|e| e.to_string()),
            dir.to_path_buf(),
        ),
        Operation::Merge => {
            let out = dir.join("merged");
            (
                merge(&out, &[dir.to_path_buf(), f.shard2.clone()])
                    .map(|_| ())
                    .map_err(|e| e.to_string()),
                out,
            )
        }
        Operation::Report => (
            write_report(
                dir,
                &ReportOptions {
                    resamples: 20,
                    trajectories: false,
                    ..Default::default()
                },
            )
            .map(|_| ())
            .map_err(|e| e.to_string()),
            PathBuf::new(),
        ),
    };
    match result {
        Err(e) if e.contains('\n') || e.contains('\r') || e.trim().is_empty() => {
            Verdict::Violation(format!("not a one-line error: {e:?}"))
        }
        Err(_) => Verdict::Rejected,
        Ok(()) if what.as_os_str().is_empty() => Verdict::Accepted,
        Ok(()) => match complete(&what, total) {
            Ok(()) => Verdict::Accepted,
            Err(e) => Verdict::Violation(e),
        },
    }
}

const CAMPAIGN: Campaign = Campaign {
    name: "results-folders",
    test_name: "fuzz_results_folders",
    inputs: 10_000,
    memory_mib: 2048,
    input_timeout: Duration::from_secs(20),
    input,
    check,
};

#[test]
fn fuzz_results_folders() {
    fuzzing::run(&CAMPAIGN);
    // Parent and children alike: remove this process's scratch root.
    if let Some(f) = FIXTURE.get() {
        let _ = std::fs::remove_dir_all(&f.root);
    }
}
