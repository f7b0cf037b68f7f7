//! A small mutation fuzzer for the test suite: deterministic inputs, each run in a child
//! process under an address-space limit and a wall-clock timeout.
//!
//! Why children: a panic is caught in-process (`catch_unwind`), but an abort (a failed
//! allocation, a stack overflow) or a hang would take the test binary down with it. So
//! the test re-executes its own binary as a child with `BUGNAV_FUZZ_CHILD=FIRST,END`,
//! under `ulimit -v` (RLIMIT_AS, POSIX `sh`); the child evaluates inputs FIRST..END and
//! prints one line per input. The parent reads the lines with a timeout: a silence longer
//! than the per-input timeout is a hang (the child is killed), an exit before END is an
//! abort; either way the input is recorded and a new child resumes after it.
//!
//! Input `k` of a campaign depends only on the campaign's seed and `k` (a splitmix64
//! stream per input), so any input can be rebuilt alone: failures are saved to
//! `$TMPDIR/bugnav-fuzz-failures/NAME-K/` for reproduction.
//!
//! Environment: `BUGNAV_FUZZ_INPUTS` overrides the number of inputs (the long campaign of
//! `bench/fuzz.sh`), `BUGNAV_FUZZ_SEED` the seed, `BUGNAV_FUZZ_JOBS` the number of
//! children run at once (default 2).
#![allow(dead_code)] // each fuzz test uses a different subset

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// splitmix64: small, fast, and good enough to drive mutations.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// The stream of input `index` of a campaign seeded `seed`.
    pub fn for_input(seed: u64, index: u64) -> Rng {
        let mut r = Rng(seed ^ index.wrapping_mul(0xd1b54a32d192ed03));
        r.next();
        r
    }
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^ (z >> 31)
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// True with probability 1/n.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }
    /// One of `items`.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Numbers that have broken parsers and size computations before.
pub const INTERESTING_NUMBERS: &[&str] = &[
    "0",
    "-0.0",
    "1",
    "-1",
    "0.085",
    "1e300",
    "-1e300",
    "4294967288",
    "4294967296",
    "1e9",
    "-1e9",
    "1e5",
    "100000.0",
    "100000.5",
    "-100001",
    "5e-324",
    "1e-300",
    "1e-9",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "2147483647",
    "1e15",
    "3.0e308",
    "1.7976931348623157e308",
    "0.1",
    "65535",
    "65536",
    "1e6",
    "-7",
    "2.5",
    "99999999999999999999999999",
];

/// Generic mutations of text or bytes: `dictionary` holds format-specific fragments.
pub fn mutate(rng: &mut Rng, input: &mut Vec<u8>, corpus: &[Vec<u8>], dictionary: &[&str]) {
    let n = input.len();
    let at = |rng: &mut Rng, n: usize| if n == 0 { 0 } else { rng.below(n + 1) };
    match rng.below(13) {
        0 if n > 0 => {
            let k = rng.below(n);
            input[k] ^= 1 << rng.below(8);
        }
        1 if n > 0 => {
            let k = rng.below(n);
            input[k] = rng.next() as u8;
        }
        2 => {
            let k = at(rng, n);
            input.insert(k, *rng.pick(b"0123456789.-+e[]{},=:\"'#\n \t_ax\x00\xff"));
        }
        3 if n > 0 => {
            let a = rng.below(n);
            let b = (a + 1 + rng.below(32)).min(n);
            input.drain(a..b);
        }
        4 if n > 0 => {
            // Duplicate a span (up to 256 bytes) elsewhere.
            let a = rng.below(n);
            let b = (a + 1 + rng.below(256)).min(n);
            let span: Vec<u8> = input[a..b].to_vec();
            let k = at(rng, n);
            input.splice(k..k, span);
        }
        5 if !corpus.is_empty() => {
            // Splice a span of another seed in.
            let other = rng.pick(corpus);
            if !other.is_empty() {
                let a = rng.below(other.len());
                let b = (a + 1 + rng.below(512)).min(other.len());
                let k = at(rng, n);
                input.splice(k..k, other[a..b].iter().copied());
            }
        }
        6 | 7 => replace_number(rng, input),
        8 if !dictionary.is_empty() => {
            // A fragment, preferably at a line start.
            let frag = rng.pick(dictionary).as_bytes().to_vec();
            let k = line_start(rng, input);
            input.splice(k..k, frag);
        }
        9 => {
            // Repeat a line many times (long lists, many keys).
            let lines = line_spans(input);
            if !lines.is_empty() {
                let (a, b) = *rng.pick(&lines);
                let line = input[a..b].to_vec();
                let most = if rng.one_in(4) { 200 } else { 4 };
                let times = 1 + rng.below(most);
                let rep: Vec<u8> = line
                    .iter()
                    .copied()
                    .cycle()
                    .take(line.len() * times)
                    .collect();
                input.splice(b..b, rep);
            }
        }
        10 => {
            let lines = line_spans(input);
            if !lines.is_empty() {
                let (a, b) = *rng.pick(&lines);
                input.drain(a..b);
            }
        }
        11 if n > 0 => input.truncate(rng.below(n)),
        _ => replace_number(rng, input),
    }
}

/// Every this many inputs, a seed goes in unmutated: those must be accepted (a check
/// that the campaign is not refusing everything for a reason of its own).
pub const SEED_EVERY: u64 = 64;

/// Input `index` of a campaign over one file: a seed from `corpus`, mutated 1 to 4 times
/// (left as it is every [`SEED_EVERY`] inputs).
pub fn mutated_seed(rng: &mut Rng, index: u64, corpus: &[Vec<u8>], dictionary: &[&str]) -> Vec<u8> {
    let mut bytes = rng.pick(corpus).clone();
    if !index.is_multiple_of(SEED_EVERY) {
        for _ in 0..1 + rng.below(4) {
            mutate(rng, &mut bytes, corpus, dictionary);
        }
    }
    bytes
}

/// Byte ranges of the lines (with their newline).
pub fn line_spans(input: &[u8]) -> Vec<(usize, usize)> {
    let mut v = Vec::new();
    let mut a = 0;
    for (i, &c) in input.iter().enumerate() {
        if c == b'\n' {
            v.push((a, i + 1));
            a = i + 1;
        }
    }
    if a < input.len() {
        v.push((a, input.len()));
    }
    v
}

fn line_start(rng: &mut Rng, input: &[u8]) -> usize {
    let lines = line_spans(input);
    if lines.is_empty() || rng.one_in(8) {
        if input.is_empty() {
            0
        } else {
            rng.below(input.len() + 1)
        }
    } else {
        rng.pick(&lines).0
    }
}

/// Replaces one number of the text with an interesting one (or a nearby value).
fn replace_number(rng: &mut Rng, input: &mut Vec<u8>) {
    let is_num = |c: u8| c.is_ascii_digit() || matches!(c, b'.' | b'-' | b'+' | b'e' | b'E');
    let starts: Vec<usize> = (0..input.len())
        .filter(|&i| {
            input[i].is_ascii_digit() && (i == 0 || !is_num(input[i - 1]) || input[i - 1] == b'-')
        })
        .collect();
    if starts.is_empty() {
        return;
    }
    let mut a = *rng.pick(&starts);
    if a > 0 && input[a - 1] == b'-' {
        a -= 1;
    }
    let mut b = a + 1;
    while b < input.len() && is_num(input[b]) {
        b += 1;
    }
    let new = if rng.one_in(3) {
        // Nearby: scale or shift the old value.
        let old: f64 = std::str::from_utf8(&input[a..b])
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1.0);
        let v = match rng.below(4) {
            0 => old * 10.0,
            1 => old + 0.5,
            2 => -old,
            _ => old / 7.0,
        };
        format!("{v:?}")
    } else {
        rng.pick(INTERESTING_NUMBERS).to_string()
    };
    input.splice(a..b, new.into_bytes());
}

/// What one input did.
#[derive(Debug)]
pub enum Verdict {
    /// Accepted and checked.
    Accepted,
    /// Refused with a proper one-line error.
    Rejected,
    /// A property does not hold (a multi-line error, the robot in a wall, ...).
    Violation(String),
}

/// The files of one input: (file name, bytes).
pub type InputFiles = Vec<(String, Vec<u8>)>;

/// One fuzz campaign.
pub struct Campaign {
    /// Its name (the format).
    pub name: &'static str,
    /// The `#[test]` function that runs it (the child runs just that one).
    pub test_name: &'static str,
    /// Inputs in the normal test run.
    pub inputs: u64,
    /// Address-space limit of a child, MiB.
    pub memory_mib: u64,
    /// Longest silence of a child on one input before it counts as a hang.
    pub input_timeout: Duration,
    /// The input files of input `k`: (file name, bytes), written to a scratch folder.
    pub input: fn(&mut Rng, u64) -> InputFiles,
    /// Evaluates the input whose files are in the folder.
    pub check: fn(&Path, u64) -> Verdict,
}

/// The counts of a campaign.
#[derive(Debug, Default)]
pub struct Report {
    /// Inputs run.
    pub tried: u64,
    /// Accepted inputs.
    pub accepted: u64,
    /// Rejected with a one-line error.
    pub rejected: u64,
    /// Inputs that panicked.
    pub panics: Vec<(u64, String)>,
    /// Inputs that killed their process (an abort, a signal).
    pub aborts: Vec<(u64, String)>,
    /// Inputs that exceeded the timeout.
    pub hangs: Vec<u64>,
    /// Property violations.
    pub violations: Vec<(u64, String)>,
}

fn seed() -> u64 {
    std::env::var("BUGNAV_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x0b06_0a5e)
}

fn input_files(c: &Campaign, index: u64) -> InputFiles {
    let mut rng = Rng::for_input(seed(), index);
    (c.input)(&mut rng, index)
}

fn write_input(dir: &Path, files: &[(String, Vec<u8>)]) {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).expect("scratch folder");
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).expect("write an input file");
    }
}

thread_local! {
    static PANIC: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// The child's side: inputs `first..end`, one line each on stdout.
fn child(c: &Campaign, first: u64, end: u64) {
    std::panic::set_hook(Box::new(|info| {
        let msg = format!("{info}").replace('\n', " ");
        PANIC.with(|p| *p.borrow_mut() = Some(msg));
    }));
    let dir = std::env::temp_dir().join(format!(
        "bugnav-fuzz-{}-{}-{first}",
        c.name,
        std::process::id()
    ));
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    for k in first..end {
        write_input(&dir, &input_files(c, k));
        let verdict = std::panic::catch_unwind(|| (c.check)(&dir, k));
        let line = match verdict {
            Ok(Verdict::Accepted) => "accepted".to_string(),
            Ok(Verdict::Rejected) => "rejected".to_string(),
            Ok(Verdict::Violation(m)) => format!("violation {}", m.replace('\n', "\\n")),
            Err(_) => format!(
                "panic {}",
                PANIC.with(|p| p.borrow_mut().take()).unwrap_or_default()
            ),
        };
        writeln!(out, "FUZZ {k} {line}").expect("stdout");
        out.flush().expect("stdout");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs children over `first..end` until every input has a verdict.
fn drive(c: &Campaign, first: u64, end: u64, report: &mut Report) {
    let mut next = first;
    while next < end {
        let mut cmd = Command::new("sh");
        cmd.arg("-c")
            .arg(format!(
                "ulimit -v {} && exec \"$0\" \"$@\"",
                c.memory_mib * 1024
            ))
            .arg(std::env::current_exe().expect("the test binary"))
            .args([c.test_name, "--exact", "--nocapture", "--test-threads", "1"])
            .env("BUGNAV_FUZZ_CHILD", format!("{next},{end}"))
            .stdout(Stdio::piped())
            .stderr(Stdio::null());
        let mut proc = cmd.spawn().expect("spawn a fuzz child");
        let stdout = proc.stdout.take().expect("piped");
        let (tx, rx) = mpsc::channel();
        let reader = std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut hung = false;
        loop {
            match rx.recv_timeout(c.input_timeout) {
                Ok(line) => {
                    // (libtest may print the test's name on the same line first.)
                    let Some(at) = line.find("FUZZ ") else {
                        continue;
                    };
                    let rest = &line[at + 5..];
                    let (k, verdict) = rest.split_once(' ').unwrap_or((rest, ""));
                    let Ok(k) = k.parse::<u64>() else { continue };
                    report.tried += 1;
                    next = k + 1;
                    let (kind, msg) = verdict.split_once(' ').unwrap_or((verdict, ""));
                    match kind {
                        "accepted" => report.accepted += 1,
                        "rejected" => report.rejected += 1,
                        "panic" => report.panics.push((k, msg.to_string())),
                        _ => report.violations.push((k, msg.to_string())),
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    hung = true;
                    let _ = proc.kill();
                    break;
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
        let status = proc.wait().expect("wait for the child");
        let _ = reader.join();
        if next >= end {
            break;
        }
        // The child stopped before the end: input `next` killed or hung it.
        report.tried += 1;
        if hung {
            report.hangs.push(next);
        } else {
            report.aborts.push((next, format!("{status}")));
        }
        next += 1;
    }
}

fn save_failure(c: &Campaign, k: u64) -> PathBuf {
    let dir = std::env::temp_dir()
        .join("bugnav-fuzz-failures")
        .join(format!("{}-{k}", c.name));
    write_input(&dir, &input_files(c, k));
    dir
}

/// Runs the campaign over `total` inputs and returns its figures (the parent side), or
/// runs the child's share and returns `None` when this process is a child.
pub fn campaign(c: &Campaign, total: u64) -> Option<(Report, f64)> {
    if let Ok(range) = std::env::var("BUGNAV_FUZZ_CHILD") {
        let (a, b) = range.split_once(',').expect("FIRST,END");
        child(c, a.parse().expect("FIRST"), b.parse().expect("END"));
        return None;
    }
    let jobs: u64 = std::env::var("BUGNAV_FUZZ_JOBS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2)
        .max(1);
    let t = Instant::now();
    let shares: Vec<Report> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..jobs)
            .map(|j| {
                let (a, b) = (total * j / jobs, total * (j + 1) / jobs);
                s.spawn(move || {
                    let mut r = Report::default();
                    drive(c, a, b, &mut r);
                    r
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("driver"))
            .collect()
    });
    let mut r = Report::default();
    for s in shares {
        r.tried += s.tried;
        r.accepted += s.accepted;
        r.rejected += s.rejected;
        r.panics.extend(s.panics);
        r.aborts.extend(s.aborts);
        r.hangs.extend(s.hangs);
        r.violations.extend(s.violations);
    }
    Some((r, t.elapsed().as_secs_f64()))
}

/// Runs the campaign ([`campaign`], `BUGNAV_FUZZ_INPUTS` inputs or the campaign's
/// number), prints the figures and asserts no panic, abort, hang or violation.
pub fn run(c: &Campaign) {
    let total: u64 = std::env::var("BUGNAV_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(c.inputs);
    let Some((r, secs)) = campaign(c, total) else {
        return;
    };
    let jobs: u64 = std::env::var("BUGNAV_FUZZ_JOBS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2)
        .max(1);
    println!(
        "fuzz {}: {} inputs tried ({} accepted, {} rejected), {} panics, {} aborts, {} hangs, \
         {} violations, in {secs:.1} s ({} children, {} MiB address space, {} s per input)",
        c.name,
        r.tried,
        r.accepted,
        r.rejected,
        r.panics.len(),
        r.aborts.len(),
        r.hangs.len(),
        r.violations.len(),
        jobs,
        c.memory_mib,
        c.input_timeout.as_secs()
    );
    let mut problems = Vec::new();
    for (k, m) in &r.panics {
        problems.push(format!(
            "panic on input {k} ({}): {m}",
            save_failure(c, *k).display()
        ));
    }
    for (k, m) in &r.aborts {
        problems.push(format!(
            "abort on input {k} ({}): {m}",
            save_failure(c, *k).display()
        ));
    }
    for k in &r.hangs {
        problems.push(format!(
            "hang on input {k} ({})",
            save_failure(c, *k).display()
        ));
    }
    for (k, m) in &r.violations {
        problems.push(format!(
            "violation on input {k} ({}): {m}",
            save_failure(c, *k).display()
        ));
    }
    problems.truncate(20);
    assert_eq!(r.tried, total, "every input has a verdict");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // A campaign that accepts nothing or refuses nothing explores nothing.
    assert!(r.accepted > 0 && r.rejected > 0, "{r:?}");
}

/// Checks a refusal: one line, naming `origin` first.
pub fn one_line_error(message: &str, origin: &str) -> Verdict {
    if message.contains('\n') || message.contains('\r') {
        Verdict::Violation(format!("error on several lines: {message:?}"))
    } else if !message.starts_with(&format!("{origin}: ")) {
        Verdict::Violation(format!("error does not name {origin}: {message:?}"))
    } else if message.len() > 2000 {
        Verdict::Violation(format!("error of {} bytes", message.len()))
    } else {
        Verdict::Rejected
    }
}

/// The repository's file `p`.
pub fn repo_file(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p)
}

/// Runs a short episode of one of the registered behaviours in `world` and checks, every
/// tick, that the robot never overlaps a wall or the target (brute force over every
/// segment, not through the grid the simulator uses).
pub fn safe_episode(world: &bugnav_sim::World, index: u64) -> Verdict {
    use bugnav_sim::episode::{EpisodeConfig, run_episode_with};
    use bugnav_sim::registry::{ALGORITHMS, ControllerParams};
    let algo = &ALGORITHMS[(index % ALGORITHMS.len() as u64) as usize];
    let mut controller = algo.build(&ControllerParams {
        seed: index,
        ..ControllerParams::default()
    });
    let cfg = EpisodeConfig {
        time_limit: 25.0,
        record_trajectory: false,
        ..EpisodeConfig::default()
    };
    let radius = cfg.robot.radius;
    let mut problem = None;
    run_episode_with(world, controller.as_mut(), &cfg, &mut |p| {
        let q = p.pose.position;
        if problem.is_none() {
            let clearance = world.clearance(q);
            if !(q.x.is_finite() && q.y.is_finite()) || clearance < radius || world.inside_wall(q) {
                problem = Some(format!(
                    "{} at tick {}: robot at ({}, {}) with clearance {clearance} < radius {radius}",
                    algo.name, p.tick, q.x, q.y
                ));
            }
        }
    });
    problem.map_or(Verdict::Accepted, Verdict::Violation)
}
