//! Mutation fuzzing of study files (TOML), from `examples/studies/`: every input is
//! refused with one line naming the file, or accepted with an episode count and episodes
//! that can be looked up. See `fuzzing/` for the harness.

mod fuzzing;

use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

use bugnav_study::study::Study;
use fuzzing::{Campaign, Rng, SEED_EVERY, Verdict, mutated_seed, one_line_error, repo_file};

const DICTIONARY: &[&str] = &[
    "[[experiment]]\nname = \"x\"\nalgorithms = [\"wf\"]\nenvironments = { generated = 1 }\n",
    "[[experiment]]\nname = \"f\"\nalgorithms = [\"com\", \"alg2\"]\nenvironments = { folder = \"../maps\" }\n",
    "environments = { folder = \"/dev\" }\n",
    "environments = { folder = \"../generated\" }\n",
    "environments = { generated = 4294967295, first_seed = 18446744073709551615 }\n",
    "environments = { generated = 3, generator = { p_straight = 2.0, wall_thickness = 1e300 } }\n",
    "noise = { odometry_sigma = [0.0, 0.1, 0.2, 0.3], velocity_sigma = [0.0, 1.0], range_dropout = [0.5, 1.0] }\n",
    "noise = { false_negative = [1.5] }\n",
    "combinations = [{ odometry_sigma = 0.1 }, { false_positive = 0.001 }]\n",
    "combinations = []\n",
    "trials = 4294967295\n",
    "trials = 0\n",
    "fn_model = \"per-tick\"\n",
    "fn_model = \"sometimes\"\n",
    "time_limit = 1e300\n",
    "time_limit = 1e9\n",
    "goal_radius = 0.0\n",
    "seed = 18446744073709551615\n",
    "[astar]\nresolution = 5e-324\npadded = true\n",
    "[astar]\nresolution = 1e-5\n",
    "algorithms = []\n",
    "algorithms = [\"wf\", \"wf\"]\n",
    "algorithms = [\"bug9\"]\n",
    "name = \"\u{7}\\u0000\"\n",
    "name = \"a,b\\\"c\"\n",
    "description = \"\"\"\nmany\nlines\n\"\"\"\n",
    "unknown = true\n",
    "[",
    "]",
    "\"",
    "= ",
];

fn corpus() -> &'static Vec<Vec<u8>> {
    static CORPUS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    CORPUS.get_or_init(|| {
        let mut files: Vec<Vec<u8>> = ["paper.toml", "smoke.toml"]
            .iter()
            .map(|f| std::fs::read(repo_file(&format!("examples/studies/{f}"))).unwrap())
            .collect();
        // A folder study and one with explicit combinations (relative to examples/studies).
        files.push(
            b"name = \"folders\"\nseed = 3\ntime_limit = 30.0\n\n[[experiment]]\nname = \"maps\"\n\
              algorithms = [\"bug2\", \"alg1\"]\nenvironments = { folder = \"../maps\" }\n\
              noise = { range_sigma = [0.0, 0.01], range_dropout = [0.0, 0.1] }\ntrials = 2\n"
                .to_vec(),
        );
        files.push(
            b"name = \"cells\"\n[astar]\nresolution = 0.2\npadded = true\n\n[[experiment]]\n\
              name = \"c\"\nalgorithms = [\"alg2\"]\nenvironments = { generated = 5, first_seed = 100, \
              generator = { p_straight = 0.5, wall_thickness = 0.4 } }\n\
              combinations = [{ odometry_sigma = 0.1 }, { false_positive = 0.001, false_negative = 0.5 }]\n\
              fn_model = \"per-tick\"\n"
                .to_vec(),
        );
        files
    })
}

fn input(rng: &mut Rng, index: u64) -> Vec<(String, Vec<u8>)> {
    vec![(
        "study.toml".into(),
        mutated_seed(rng, index, corpus(), DICTIONARY),
    )]
}

fn check(dir: &Path, index: u64) -> Verdict {
    let bytes = std::fs::read(dir.join("study.toml")).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let origin = "fuzz-study.toml";
    // Folders are relative to examples/studies, as for the example files.
    let base = repo_file("examples/studies");
    match Study::from_toml(&text, origin, &base) {
        Err(e) => {
            if index.is_multiple_of(SEED_EVERY) {
                return Verdict::Violation(format!("a seed study is refused: {e}"));
            }
            one_line_error(&e.to_string(), origin)
        }
        Ok(study) => {
            let n = study.episodes();
            for id in [0, n / 2, n.saturating_sub(1)] {
                let Some(key) = study.episode(id) else {
                    return Verdict::Violation(format!("episode {id} of {n} has no key"));
                };
                let _ = study.seeds(&key);
                let _ = study.recognition(&key);
            }
            if study.episode(n).is_some() {
                return Verdict::Violation(format!("episode {n} of {n} exists"));
            }
            Verdict::Accepted
        }
    }
}

const CAMPAIGN: Campaign = Campaign {
    name: "study-toml",
    test_name: "fuzz_study_files",
    inputs: 10_000,
    memory_mib: 1024,
    input_timeout: Duration::from_secs(20),
    input,
    check,
};

#[test]
fn fuzz_study_files() {
    fuzzing::run(&CAMPAIGN);
}
