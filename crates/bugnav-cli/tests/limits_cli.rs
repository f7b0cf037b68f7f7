//! The limits of the CLI, end to end: inputs are never overwritten, outputs are replaced
//! atomically (a kill at any moment leaves the old file or the new one), and absurd sizes
//! (coordinates, episode lengths, raster resolutions, image files) are refused at once
//! with one line naming the flag or key and the limit.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::*;

/// A bound that only a hang exceeds (the refusals take milliseconds; what they replace
/// ran for hours or ran out of memory): a hang detector, not a speed target, so generous
/// enough for a loaded machine.
const HANG: std::time::Duration = std::time::Duration::from_secs(60);

/// One line on stderr naming every `needle`; no panic, no file written beyond `out`.
fn refused(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{err} (wanted {n:?})");
    }
    assert!(err.len() < 400, "a long line: {err}");
}

fn timed(args: &[&str]) -> (Output, f64) {
    let t = Instant::now();
    let o = bugnav(args);
    (o, t.elapsed().as_secs_f64())
}

/// `bugnav` under an address-space limit of `mib` MiB (`ulimit -v`).
fn bugnav_limited(mib: u64, args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {} && exec \"$0\" \"$@\"", mib * 1024))
        .arg(env!("CARGO_BIN_EXE_bugnav"))
        .args(args)
        .output()
        .expect("sh runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn visible_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

#[test]
fn convert_never_overwrites_its_input() {
    let d = tmp("no-overwrite");
    std::fs::create_dir_all(&d).unwrap();
    let pgm = d.join("room.pgm");
    ok(&bugnav(&[
        "env",
        "convert",
        &repo("examples/maps/room_box.toml"),
        s(&pgm),
    ]));
    let original = std::fs::read(&pgm).unwrap();
    let yaml = d.join("room.yaml");
    let args = [
        "env",
        "convert",
        s(&pgm),
        s(&yaml),
        "--resolution",
        "0.05",
        "--start",
        "-2,-2",
        "--target",
        "2,2",
    ];
    let out = ok(&bugnav(&args));
    assert!(out.contains("room-1.pgm"), "{out}");
    assert_eq!(
        std::fs::read(&pgm).unwrap(),
        original,
        "the input was overwritten"
    );
    let text = std::fs::read_to_string(&yaml).unwrap();
    assert!(text.contains("image: \"room-1.pgm\""), "{text}");
    // Again: the YAML's own image is replaced, no third image appears.
    ok(&bugnav(&args));
    assert_eq!(visible_files(&d), ["room-1.pgm", "room.pgm", "room.yaml"]);
    assert_eq!(std::fs::read(&pgm).unwrap(), original);
    // The converted map reads back.
    ok(&bugnav(&["env", "astar", s(&yaml)]));

    // The output is the input, however spelled: refused, the file untouched.
    let toml = d.join("m.toml");
    std::fs::copy(repo("examples/maps/one_wall.toml"), &toml).unwrap();
    let before = std::fs::read(&toml).unwrap();
    std::fs::hard_link(&toml, d.join("hard.toml")).unwrap();
    std::os::unix::fs::symlink(&toml, d.join("soft.svg")).unwrap();
    let dotted = d.join(".").join("m.toml");
    for out in [dotted, d.join("hard.toml"), d.join("soft.svg")] {
        refused(
            &bugnav(&["env", "convert", s(&toml), s(&out)]),
            &["never overwritten"],
        );
    }
    assert_eq!(std::fs::read(&toml).unwrap(), before);
    // A map_server input: neither its YAML nor its image is written over.
    refused(
        &bugnav(&["env", "convert", s(&yaml), s(&d.join("room-1.pgm"))]),
        &["never overwritten"],
    );
    refused(
        &bugnav(&["env", "convert", s(&yaml), s(&yaml)]),
        &["never overwritten"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn yaml_outputs_keep_unrelated_images() {
    let d = tmp("unrelated");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("lab.pgm"), b"not ours").unwrap();
    let yaml = d.join("lab.yaml");
    ok(&bugnav(&[
        "env",
        "convert",
        &repo("examples/maps/room_box.toml"),
        s(&yaml),
    ]));
    assert_eq!(std::fs::read(d.join("lab.pgm")).unwrap(), b"not ours");
    ok(&bugnav(&["env", "astar", s(&yaml)]));
    ok(&bugnav(&[
        "env",
        "generate",
        "--seed",
        "3",
        "--out",
        s(&yaml),
    ]));
    assert_eq!(std::fs::read(d.join("lab.pgm")).unwrap(), b"not ours");
    assert_eq!(visible_files(&d), ["lab-1.pgm", "lab.pgm", "lab.yaml"]);
    // A previous output of the same command is replaced in place.
    let own = d.join("own.yaml");
    ok(&bugnav(&[
        "env",
        "generate",
        "--seed",
        "1",
        "--out",
        s(&own),
    ]));
    ok(&bugnav(&[
        "env",
        "generate",
        "--seed",
        "2",
        "--out",
        s(&own),
    ]));
    assert!(
        std::fs::read_to_string(&own)
            .unwrap()
            .contains("image: \"own.pgm\"")
    );
    assert!(!d.join("own-1.pgm").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

fn args_of(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// splitmix64, for the kill delays.
fn delays(seed: u64, n: usize, max_us: u64) -> Vec<u64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x.wrapping_add(0x9e3779b97f4a7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
            (z ^ (z >> 31)) % max_us
        })
        .collect()
}

/// Runs `args` and SIGKILLs it after `us` microseconds (if still running).
fn kill_after(args: &[&str], us: u64) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_bugnav"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_micros(us));
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn killed_runs_leave_old_or_new_files_and_a_rerun_finishes() {
    let d = tmp("kill-run");
    let reference = d.join("reference");
    let target = d.join("killed");
    let run = |out: &Path| {
        vec![
            "run".to_string(),
            "--map".into(),
            repo("examples/maps/com_trap.toml"),
            "--algo".into(),
            "com".into(),
            "--time-limit".into(),
            "3000".into(),
            "--out".into(),
            s(out).into(),
            // Each run writes over the last: the test is that overwriting is atomic.
            "--force".into(),
        ]
    };
    let r = run(&reference);
    ok(&bugnav(&args_of(&r)));
    let t = Instant::now();
    ok(&bugnav(&args_of(&r)));
    let whole_us = (t.elapsed().as_micros() as u64).max(1000);
    let files = ["run.svg", "summary.json", "trajectory.csv"];
    let want: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(reference.join(f)).unwrap())
        .collect();
    let k = run(&target);
    for us in delays(17, 25, whole_us * 3 / 2) {
        kill_after(&args_of(&k), us);
        for (f, w) in files.iter().zip(&want) {
            if let Ok(got) = std::fs::read(target.join(f)) {
                assert!(got == *w, "{f} is half-written after a kill at {us} us");
            }
        }
    }
    ok(&bugnav(&args_of(&k)));
    for (f, w) in files.iter().zip(&want) {
        assert_eq!(std::fs::read(target.join(f)).unwrap(), *w, "{f}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn killed_conversions_leave_a_consistent_map_and_a_rerun_finishes() {
    let d = tmp("kill-convert");
    std::fs::create_dir_all(d.join("ref")).unwrap();
    std::fs::create_dir_all(d.join("k")).unwrap();
    let map = repo("examples/generated/seed_2.toml");
    let conv = |out: &Path| bugnav(&["env", "convert", &map, s(out), "--out-resolution", "0.004"]);
    let t = Instant::now();
    ok(&conv(&d.join("ref/m.yaml")));
    let whole_us = (t.elapsed().as_micros() as u64).max(1000);
    let want_yaml = std::fs::read(d.join("ref/m.yaml")).unwrap();
    let want_pgm = std::fs::read(d.join("ref/m.pgm")).unwrap();
    let out = d.join("k/m.yaml");
    for us in delays(5, 25, whole_us * 3 / 2) {
        kill_after(
            &["env", "convert", &map, s(&out), "--out-resolution", "0.004"],
            us,
        );
        if let Ok(y) = std::fs::read(&out) {
            assert!(
                y == want_yaml,
                "m.yaml half-written after a kill at {us} us"
            );
            // A YAML in place always has its whole image.
            assert_eq!(std::fs::read(d.join("k/m.pgm")).unwrap(), want_pgm);
        }
        if let Ok(p) = std::fs::read(d.join("k/m.pgm")) {
            assert!(p == want_pgm, "m.pgm half-written after a kill at {us} us");
        }
        assert!(
            !d.join("k/m-1.pgm").exists(),
            "a rerun recognises its own image"
        );
    }
    ok(&conv(&out));
    assert_eq!(visible_files(&d.join("k")), ["m.pgm", "m.yaml"]);
    assert_eq!(std::fs::read(&out).unwrap(), want_yaml);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn episode_length_is_limited_before_anything_runs() {
    let d = tmp("ticks");
    let map = repo("examples/maps/room_box.toml");
    for (flag, value) in [("--time-limit", "1e9"), ("--tick-rate", "1e300")] {
        let (o, secs) = timed(&[
            "run",
            "--map",
            &map,
            "--algo",
            "wf",
            flag,
            value,
            "--out",
            s(&d),
        ]);
        refused(&o, &["--time-limit", "--tick-rate", "10000000 ticks"]);
        assert!(secs < HANG.as_secs_f64(), "{secs} s");
        assert!(!d.exists(), "nothing is written");
    }
    // A long limit that the robot does not use costs nothing: the trajectory is streamed
    // (512 MiB would not hold 10^7 samples reserved up front).
    let o = bugnav_limited(
        512,
        &[
            "run",
            "--map",
            &repo("examples/maps/one_wall.toml"),
            "--algo",
            "bug2",
            "--time-limit",
            "1000000",
            "--out",
            s(&d),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&d)["outcome"], "reached_goal");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn long_runs_stream_their_trajectory() {
    // 200 000 ticks of the wall follower, which never stops; the file is written row by
    // row.
    let d = tmp("stream");
    let o = bugnav_limited(
        512,
        &[
            "run",
            "--map",
            &repo("examples/maps/room_box.toml"),
            "--algo",
            "wf",
            "--time-limit",
            "20000",
            "--out",
            s(&d),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&d)["ticks"], 200_000);
    let csv = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count(), 200_002);
    assert!(csv.lines().last().unwrap().starts_with("200000,20000.0,"));
    let svg = std::fs::read_to_string(d.join("run.svg")).unwrap();
    assert!(svg.len() < 8_000_000, "{} bytes", svg.len());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn raster_sizes_are_limited_before_allocating() {
    let map = repo("examples/maps/room_box.toml");
    for grid in ["1e-5", "5e-324"] {
        let (o, secs) = timed(&["env", "astar", &map, "--grid", grid]);
        refused(&o, &["--grid", "room_box.toml", "limit of 4194304"]);
        assert!(secs < HANG.as_secs_f64(), "{secs} s");
    }
    let d = tmp("raster");
    std::fs::create_dir_all(&d).unwrap();
    for ext in ["png", "pgm", "yaml"] {
        let out = d.join(format!("m.{ext}"));
        let (o, secs) = timed(&["env", "convert", &map, s(&out), "--out-resolution", "1e-5"]);
        refused(&o, &["--out-resolution", "limit of 67108864"]);
        assert!(secs < HANG.as_secs_f64(), "{secs} s");
        assert!(!out.exists());
    }
    // A huge inflation blocks everything, at once.
    let (o, secs) = timed(&["env", "astar", &map, "--inflate", "1e300"]);
    refused(&o, &["start lies in a wall cell", "1e300"]);
    assert!(secs < HANG.as_secs_f64(), "{secs} s");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn image_files_must_be_regular_and_bounded() {
    let d = tmp("images");
    std::fs::create_dir_all(&d).unwrap();
    let yaml = d.join("z.yaml");
    std::fs::write(
        &yaml,
        "image: /dev/zero\nresolution: 0.1\norigin: [0, 0, 0]\n",
    )
    .unwrap();
    let (o, secs) = timed(&["env", "astar", s(&yaml)]);
    refused(&o, &["z.yaml", "/dev/zero", "not a regular file"]);
    assert!(secs < HANG.as_secs_f64(), "{secs} s");
    // A .pgm map that is a device, and one too large to be an image (sparse: no disk).
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.pgm")).unwrap();
    refused(
        &bugnav(&["env", "astar", s(&d.join("zero.pgm"))]),
        &["zero.pgm", "not a regular file"],
    );
    let big = d.join("big.png");
    std::fs::File::create(&big)
        .unwrap()
        .set_len((256 << 20) + 1)
        .unwrap();
    refused(
        &bugnav(&[
            "run",
            "--map",
            s(&big),
            "--algo",
            "wf",
            "--out",
            s(&d.join("o")),
        ]),
        &["big.png", "268435457 bytes", "limit of 268435456"],
    );
    std::fs::write(
        &yaml,
        "image: big.png\nresolution: 0.1\norigin: [0, 0, 0]\n",
    )
    .unwrap();
    refused(
        &bugnav(&["env", "astar", s(&yaml)]),
        &["z.yaml", "big.png", "limit of 268435456"],
    );
    // A YAML that is itself huge.
    let huge = d.join("huge.yaml");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len((1 << 20) + 1)
        .unwrap();
    refused(
        &bugnav(&["env", "astar", s(&huge)]),
        &["huge.yaml", "limit of 1048576"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

fn room_with(extra: &str) -> String {
    std::fs::read_to_string(repo("examples/maps/room_box.toml")).unwrap() + extra
}

#[test]
fn huge_coordinates_are_refused_by_key() {
    let d = tmp("coordinates");
    std::fs::create_dir_all(&d).unwrap();
    for x in ["1e300", "4294967288.0", "1e9"] {
        let f = d.join("big.toml");
        std::fs::write(
            &f,
            room_with(&format!(
                "\n[[walls]]\ntype = \"segment\"\nfrom = [{x}, 0.0]\nto = [{x}, 1.0]\n"
            )),
        )
        .unwrap();
        let (o, secs) = timed(&[
            "run",
            "--map",
            s(&f),
            "--algo",
            "wf",
            "--out",
            s(&d.join("o")),
        ]);
        refused(&o, &["big.toml", "walls[1].from", "limit of +-100000 m"]);
        assert!(secs < HANG.as_secs_f64(), "{secs} s");
    }
    // A 20 km arena is within the limits and runs in bounded memory (the collision grid
    // of 1 m cells would take 9.6 GB; 256 MiB is plenty with larger cells).
    let f = d.join("arena.toml");
    let text = room_with("")
        .replace("min = [-5.0, -5.0]", "min = [-1e4, -1e4]")
        .replace("max = [5.0, 5.0]", "max = [1e4, 1e4]");
    std::fs::write(&f, text).unwrap();
    let o = bugnav_limited(
        256,
        &[
            "run",
            "--map",
            s(&f),
            "--algo",
            "wf",
            "--out",
            s(&d.join("o")),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn rasters_beyond_the_coordinate_limit_are_refused() {
    let d = tmp("raster-origin");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("m.pgm"), b"P2 2 2 255\n254 254\n254 254\n").unwrap();
    let yaml = d.join("m.yaml");
    std::fs::write(
        &yaml,
        "image: m.pgm\nresolution: 0.5\norigin: [1e300, 0, 0]\nstart: [0.5, 0.5]\ntarget: [0.6, 0.6]\n",
    )
    .unwrap();
    refused(
        &bugnav(&["env", "astar", s(&yaml)]),
        &["m.yaml", "limit of +-100000 m"],
    );
    let pgm: PathBuf = d.join("m.pgm");
    refused(
        &bugnav(&[
            "env",
            "astar",
            s(&pgm),
            "--resolution",
            "1e6",
            "--start",
            "1,1",
            "--target",
            "2,2",
        ]),
        &["m.pgm", "limit of +-100000 m"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}
