//! Seeded mutation fuzzing of results folders: a complete or interrupted sweep's files
//! (`study.toml`, `provenance.json`, `runs.csv`, `runs.csv.part`, `runs.parquet`) are
//! mutated (bytes flipped, cut, inserted, lines repeated or swapped, numbers replaced by
//! huge, negative or non-numbers, files emptied, removed or swapped), and then the folder
//! is resumed (`run_study`), merged with a good shard, or reported on. Every input must
//! end in a result or a one-line error: no panic, no abort, no hang. An accepted resume
//! must leave a complete folder whose rows are the study's episodes in order.
//!
//! The inputs run in a child process (this test binary again) under an address-space
//! limit (`prlimit --as`), with a watchdog thread that ends it if one input takes more
//! than a few seconds; the parent reads its counts. `BUGNAV_FUZZ_RESULTS=N` sets the
//! number of inputs (default 10 000; `bench/fuzz.sh` runs more).

use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use bugnav_core::rng::Pcg32;
use bugnav_report::report::{ReportOptions, write_report};
use bugnav_study::merge::merge;
use bugnav_study::output::read_rows;
use bugnav_study::runner::{RunOptions, Shard, run_study};
use bugnav_study::study::Study;

/// The child's switch and its number of inputs.
const CHILD: &str = "BUGNAV_FUZZ_RESULTS_CHILD";
/// Address-space limit of the child, bytes.
const MEMORY_LIMIT: u64 = 4 << 30;
/// Longest one input may take.
const INPUT_TIMEOUT: Duration = Duration::from_secs(20);

const STUDY: &str = "name = \"fuzz\"\nseed = 9\ntime_limit = 5.0\n\n[[experiment]]\nname = \"x\"\nalgorithms = [\"com1\", \"alg2\"]\nenvironments = { folder = \"maps\" }\nnoise = { odometry_sigma = [0.0, 0.05] }\n";

#[test]
fn mutated_results_folders_give_results_or_one_line_errors() {
    let inputs: u64 = std::env::var("BUGNAV_FUZZ_RESULTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let started = Instant::now();
    let out = std::process::Command::new("prlimit")
        .arg(format!("--as={MEMORY_LIMIT}"))
        .arg("--")
        .arg(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "child",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, inputs.to_string())
        .output()
        .expect("prlimit (util-linux) runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let last = stdout
        .lines()
        .rfind(|l| l.contains("fuzz results:"))
        .and_then(|l| l.split_once("fuzz results:"))
        .map_or(String::new(), |(_, counts)| {
            format!("fuzz results:{counts}")
        });
    assert!(
        out.status.success() && !last.is_empty(),
        "the fuzzing child failed ({}): {}\n{}",
        out.status,
        stdout.lines().rev().take(5).collect::<Vec<_>>().join("\n"),
        stderr.lines().rev().take(20).collect::<Vec<_>>().join("\n")
    );
    for l in stdout.lines().filter_map(|l| l.split_once("time:")) {
        eprintln!("time:{}", l.1);
    }
    eprintln!("{last} in {:.1} s", started.elapsed().as_secs_f64());
    assert!(last.contains(" panics 0,"), "{last}");
}

/// One mutation of some bytes.
fn mutate(bytes: &mut Vec<u8>, rng: &mut Pcg32) {
    let n = bytes.len() as u32;
    let at = |rng: &mut Pcg32| if n == 0 { 0 } else { rng.below(n) as usize };
    match rng.below(10) {
        0 if n > 0 => {
            let i = at(rng);
            bytes[i] ^= 1 << rng.below(8);
        }
        1 => bytes.truncate(at(rng)),
        2 if n > 0 => {
            let i = at(rng);
            let len = (rng.below(40) as usize).min(bytes.len() - i);
            bytes.drain(i..i + len);
        }
        3 => {
            let i = at(rng);
            let junk: Vec<u8> = (0..rng.below(12)).map(|_| rng.below(256) as u8).collect();
            bytes.splice(i..i, junk);
        }
        4 | 5 => {
            // Repeat, drop or swap whole lines.
            let text = String::from_utf8_lossy(bytes).into_owned();
            let mut lines: Vec<&str> = text.split_inclusive('\n').collect();
            if !lines.is_empty() {
                let i = rng.below(lines.len() as u32) as usize;
                let j = rng.below(lines.len() as u32) as usize;
                match rng.below(3) {
                    0 => lines.insert(j, lines[i]),
                    1 => {
                        lines.remove(i);
                    }
                    _ => lines.swap(i, j),
                }
            }
            *bytes = lines.concat().into_bytes();
        }
        6 | 7 => {
            // A number replaced by another kind of number.
            let text = String::from_utf8_lossy(bytes).into_owned();
            let starts: Vec<usize> = text
                .char_indices()
                .filter(|(i, c)| {
                    c.is_ascii_digit()
                        && (*i == 0 || !text.as_bytes()[i - 1].is_ascii_alphanumeric())
                })
                .map(|(i, _)| i)
                .collect();
            if !starts.is_empty() {
                let s = starts[rng.below(starts.len() as u32) as usize];
                let e = text[s..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                    .map_or(text.len(), |k| s + k);
                let choices = [
                    "18446744073709551615",
                    "18446744073709551616",
                    "-1",
                    "NaN",
                    "inf",
                    "1e308",
                    "0",
                    "4294967296",
                    "",
                ];
                let r = choices[rng.below(choices.len() as u32) as usize];
                *bytes = format!("{}{r}{}", &text[..s], &text[e..]).into_bytes();
            }
        }
        8 => bytes.clear(),
        _ => {
            // A quote, comma or newline where it does not belong.
            let i = at(rng);
            let c = [b'"', b',', b'\n', b'\r', b'\\', 0][rng.below(6) as usize];
            bytes.insert(i, c);
        }
    }
}

/// The result files of a folder, as mutation targets.
const FILES: [&str; 5] = [
    "study.toml",
    "provenance.json",
    "runs.csv",
    "runs.csv.part",
    "runs.parquet",
];

fn copy_folder(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Mutates the folder `dir`: 1 to 3 changes to its files, sometimes a rename of the
/// complete `runs.csv` to `runs.csv.part` (an interrupted sweep) or a file removed.
fn mutate_folder(dir: &Path, rng: &mut Pcg32) {
    if rng.below(2) == 0 {
        let _ = std::fs::rename(dir.join("runs.csv"), dir.join("runs.csv.part"));
    }
    for _ in 0..=rng.below(3) {
        let name = FILES[rng.below(FILES.len() as u32) as usize];
        let path = dir.join(name);
        match rng.below(12) {
            0 => {
                let _ = std::fs::remove_file(&path);
            }
            1 => {
                let other = FILES[rng.below(FILES.len() as u32) as usize];
                let _ = std::fs::copy(dir.join(other), &path);
            }
            _ => {
                let mut bytes = std::fs::read(&path).unwrap_or_default();
                mutate(&mut bytes, rng);
                std::fs::write(&path, bytes).unwrap();
            }
        }
    }
}

/// A refusal must be one line.
fn one_line(e: &str, what: &str, counts: &mut Counts) {
    if e.contains('\n') || e.trim().is_empty() {
        counts.bad_errors += 1;
        if counts.bad_errors <= 3 {
            println!("{what}: not a one-line error: {e:?}");
        }
    } else {
        counts.refused += 1;
    }
}

#[derive(Default)]
struct Counts {
    inputs: u64,
    accepted: u64,
    refused: u64,
    panics: u64,
    bad_errors: u64,
    wrong: u64,
}

/// The fuzzing itself (run by the test above in a child process).
#[test]
#[ignore = "the child process of mutated_results_folders_give_results_or_one_line_errors"]
fn child() {
    let Some(n) = std::env::var(CHILD)
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    else {
        return;
    };
    let shm = Path::new("/dev/shm");
    let base = if shm.is_dir() {
        shm.to_path_buf()
    } else {
        std::env::temp_dir()
    };
    let root = base.join(format!("bugnav-fuzz-results-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("maps")).unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::copy(
        repo.join("examples/maps/one_wall.toml"),
        root.join("maps/one_wall.toml"),
    )
    .unwrap();
    let study = Study::from_toml(STUDY, "fuzz study", &root).unwrap();
    let total = study.episodes();
    let stop = AtomicBool::new(false);
    let opts = |shard| RunOptions {
        jobs: 1,
        shard,
        force: false,
        if_incomplete: false,
        trajectories: false,
        stop: &stop,
        progress: &|_, _| {},
    };
    let reference = root.join("reference");
    run_study(&study, &reference, &opts(Shard::WHOLE)).unwrap();
    let shards: Vec<PathBuf> = (1..=2).map(|k| root.join(format!("shard{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        let shard = Shard {
            index: k as u64 + 1,
            count: 2,
        };
        run_study(&study, s, &opts(shard)).unwrap();
    }

    // The watchdog: an input that takes too long ends the process with its number.
    static CURRENT: AtomicU64 = AtomicU64::new(0);
    static SINCE_MS: AtomicU64 = AtomicU64::new(0);
    let epoch = Instant::now();
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(200));
            let since = Duration::from_millis(SINCE_MS.load(Ordering::Relaxed));
            if epoch.elapsed().saturating_sub(since) > INPUT_TIMEOUT {
                println!(
                    "HANG: input {} ran for more than {INPUT_TIMEOUT:?}",
                    CURRENT.load(Ordering::Relaxed)
                );
                std::process::exit(3);
            }
        }
    });
    std::panic::set_hook(Box::new(|info| {
        println!("PANIC at input {}: {info}", CURRENT.load(Ordering::Relaxed));
    }));

    let mut rng = Pcg32::new(0x5EED_F0_22);
    let mut c = Counts::default();
    let mut spent = [0.0f64; 3];
    let work = root.join("work");
    let merged = root.join("merged");
    for i in 0..n {
        CURRENT.store(i, Ordering::Relaxed);
        SINCE_MS.store(epoch.elapsed().as_millis() as u64, Ordering::Relaxed);
        c.inputs += 1;
        let op = rng.below(10);
        let source = if op < 7 { &reference } else { &shards[0] };
        copy_folder(source, &work);
        mutate_folder(&work, &mut rng);
        let clock = Instant::now();
        let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| match op {
            // Resume the mutated folder (as the whole study, or its own shard).
            0..=6 => match run_study(&study, &work, &opts(Shard::WHOLE)) {
                Ok(s) => {
                    let (rows, dropped) = read_rows(&work.join("runs.csv")).unwrap();
                    let ids: Vec<u64> = rows.iter().map(|r| r.episode).collect();
                    let good =
                        !dropped && s.written == total && ids == (0..total).collect::<Vec<_>>();
                    Some(if good {
                        Ok(())
                    } else {
                        Err(format!("accepted but wrong: {ids:?}"))
                    })
                }
                Err(e) => Some(Err(e.to_string())).map(|r| r.map_err(|e| format!("refused:{e}"))),
            },
            // Merge the mutated shard with the good one.
            7 | 8 => {
                let _ = std::fs::remove_dir_all(&merged);
                match merge(&merged, &[work.clone(), shards[1].clone()]) {
                    Ok(m) if m.episodes == total => Some(Ok(())),
                    Ok(m) => Some(Err(format!("accepted but wrong: {} episodes", m.episodes))),
                    Err(e) => Some(Err(format!("refused:{e}"))),
                }
            }
            // Report on it.
            _ => match write_report(
                &work,
                &ReportOptions {
                    resamples: 20,
                    trajectories: false,
                },
            ) {
                Ok(_) => Some(Ok(())),
                Err(e) => Some(Err(format!("refused:{e}"))),
            },
        }));
        spent[match op {
            0..=6 => 0,
            7 | 8 => 1,
            _ => 2,
        }] += clock.elapsed().as_secs_f64();
        match outcome {
            Err(_) => c.panics += 1,
            Ok(Some(Ok(()))) => c.accepted += 1,
            Ok(Some(Err(e))) => match e.strip_prefix("refused:") {
                Some(msg) => one_line(msg, &format!("input {i}"), &mut c),
                None => {
                    c.wrong += 1;
                    if c.wrong <= 3 {
                        println!("input {i}: {e}");
                    }
                }
            },
            Ok(None) => {}
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    println!(
        "time: resume {:.1} s, merge {:.1} s, report {:.1} s",
        spent[0], spent[1], spent[2]
    );
    println!(
        "fuzz results: inputs {}, accepted {}, refused {}, panics {}, multi-line errors {}, wrong {}, aborts 0, hangs 0",
        c.inputs, c.accepted, c.refused, c.panics, c.bad_errors, c.wrong
    );
    assert_eq!(c.bad_errors + c.wrong, 0, "see above");
}
