//! Mutation fuzzing of native map files (TOML), from the example and generated maps:
//! every input is refused with one line naming the file, or accepted and then driven
//! through a short episode in which the robot never overlaps a wall. See `fuzzing/` for
//! the harness (child processes, memory limit, timeout).

mod fuzzing;

use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

use bugnav_env::load::{ImportOptions, load_map};
use bugnav_sim::World;
use fuzzing::{
    Campaign, Rng, SEED_EVERY, Verdict, mutated_seed, one_line_error, repo_file, safe_episode,
};

const DICTIONARY: &[&str] = &[
    "[[walls]]\ntype = \"segment\"\nfrom = [0.0, 0.0]\nto = [1.0, 1.0]\n",
    "[[walls]]\ntype = \"box\"\ncenter = [1.0, -1.0]\nsize = [0.5, 2.0]\nangle = 0.7\n",
    "[[walls]]\ntype = \"box\"\ncenter = [1e300, 0.0]\nsize = [1e300, 1e300]\n",
    "[[walls]]\ntype = \"segment\"\nfrom = [4294967288.0, 0.0]\nto = [4294967288.0, 1.0]\n",
    "[[walls]]\ntype = \"segment\"\nfrom = [-1e5, -1e5]\nto = [1e5, 1e5]\n",
    "[arena]\nmin = [-1e4, -1e4]\nmax = [1e4, 1e4]\n",
    "[arena]\nmin = [-1e5, -1e5]\nmax = [1e5, 1e5]\n",
    "[start]\nposition = [0.0, 0.0]\nheading = 1e300\n",
    "[target]\nposition = [1.0, 1.0]\nradius = 1e300\n",
    "radius = 0.0\n",
    "angle = -1e300\n",
    "heading = nan\n",
    "name = \"\u{1F916}\"\n",
    "description = \"\"\"\nline\n\"\"\"\n",
    "type = \"circle\"\n",
    "unknown = 1\n",
    "walls = []\n",
    "size = [0.0, -1.0]\n",
    "[[walls]]\n",
    "[",
    "\"",
    "= [",
];

fn corpus() -> &'static Vec<Vec<u8>> {
    static CORPUS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    CORPUS.get_or_init(|| {
        let mut files = Vec::new();
        for dir in ["examples/maps", "examples/generated"] {
            let mut paths: Vec<_> = std::fs::read_dir(repo_file(dir))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            paths.sort();
            files.extend(paths.iter().map(|p| std::fs::read(p).unwrap()));
        }
        assert!(files.len() >= 9);
        files
    })
}

fn input(rng: &mut Rng, index: u64) -> Vec<(String, Vec<u8>)> {
    vec![(
        "map.toml".into(),
        mutated_seed(rng, index, corpus(), DICTIONARY),
    )]
}

fn check(dir: &Path, index: u64) -> Verdict {
    let path = dir.join("map.toml");
    match load_map(&path, &ImportOptions::default()) {
        Err(e) => {
            if index.is_multiple_of(SEED_EVERY) {
                return Verdict::Violation(format!("an example map is refused: {e}"));
            }
            one_line_error(&e.to_string(), &path.display().to_string())
        }
        Ok(map) => safe_episode(&World::new(map), index),
    }
}

const CAMPAIGN: Campaign = Campaign {
    name: "native-toml",
    test_name: "fuzz_native_maps",
    inputs: 10_000,
    memory_mib: 1024,
    input_timeout: Duration::from_secs(20),
    input,
    check,
};

#[test]
fn fuzz_native_maps() {
    fuzzing::run(&CAMPAIGN);
}
