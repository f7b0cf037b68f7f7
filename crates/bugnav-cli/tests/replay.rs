//! `bugnav run` writes the range readings of every tick into the trajectory (the ray
//! columns) and a self-contained replay.html; neither changes anything else it writes.

mod common;

use std::path::Path;

use bugnav_core::Range;
use bugnav_sim::robot::Pose;
use bugnav_sim::sensors::RangeSensors;
use bugnav_sim::world::QueryScratch;
use bugnav_sim::{Map, World};
use bugnav_study::output::float_field;
use common::*;

fn run(map: &str, algo: &str, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        "--map",
        map,
        "--algo",
        algo,
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    ok(&bugnav(&args));
}

/// The data array `name` of a replay page (`"name":[...]`).
fn replay_array(html: &str, name: &str) -> Vec<String> {
    let key = format!("\"{name}\":[");
    let start = html
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in the replay"))
        + key.len();
    let end = start + html[start..].find(']').unwrap();
    html[start..end].split(',').map(str::to_string).collect()
}

#[test]
fn the_ray_columns_are_added_after_the_others_and_change_nothing_else() {
    let root = tmp("rays");
    for (map, algo, rays) in [
        ("reversal.toml", "alg2", 24),
        ("room_box.toml", "bug2", 24),
        ("room_box.toml", "tangentbug", 120),
    ] {
        let map = repo(&format!("examples/maps/{map}"));
        let (with, without) = (root.join(format!("{algo}-rays")), root.join(algo));
        run(&map, algo, &with, &[]);
        run(&map, algo, &without, &["--no-rays"]);
        let a = std::fs::read_to_string(with.join("trajectory.csv")).unwrap();
        let b = std::fs::read_to_string(without.join("trajectory.csv")).unwrap();
        let (a, b): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
        assert_eq!(a.len(), b.len());
        for (k, (la, lb)) in a.iter().zip(&b).enumerate() {
            let rest = la
                .strip_prefix(lb)
                .unwrap_or_else(|| panic!("{algo} line {k}: {la} does not extend {lb}"));
            let fields: Vec<&str> = rest.split(',').skip(1).collect();
            assert_eq!(fields.len(), rays, "{algo} line {k}");
            if k == 0 {
                assert_eq!(fields[0], "ray_0");
            } else if k == a.len() - 1 {
                assert!(
                    fields.iter().all(|f| f.is_empty()),
                    "the final row has no readings"
                );
            } else {
                assert!(
                    fields
                        .iter()
                        .all(|f| f.is_empty() || f.parse::<f64>().is_ok())
                );
            }
        }
        for f in ["run.svg", "summary.json"] {
            assert_eq!(
                std::fs::read(with.join(f)).unwrap(),
                std::fs::read(without.join(f)).unwrap(),
                "{algo}: {f}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn the_first_ticks_rays_are_the_scan_from_the_start() {
    let out = tmp("rays-start");
    let map = repo("examples/maps/room_box.toml");
    run(&map, "alg2", &out, &[]);
    let world = World::new(Map::load(&map).unwrap());
    let pose = Pose {
        position: world.map.start_position(),
        heading: world.map.start.heading,
    };
    let radius = bugnav_sim::robot::RobotParams::default().radius;
    let scan = RangeSensors::footbot(radius).scan(&world, &pose, &mut QueryScratch::default());
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let first: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    let rays = &first[first.len() - 24..];
    for (j, r) in scan.rays.iter().enumerate() {
        let want = match r {
            Range::Hit(d) => float_field(*d),
            Range::OutOfRange => String::new(),
        };
        assert_eq!(rays[j], want, "ray {j}");
    }
    assert!(rays.iter().any(|r| !r.is_empty()), "the start sees a wall");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn run_writes_a_self_contained_replay_of_every_tick() {
    let out = tmp("replay");
    run(&repo("examples/maps/reversal.toml"), "alg2", &out, &[]);
    let html = std::fs::read_to_string(out.join("replay.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Nothing fetched: no scripts, styles or images from elsewhere.
    for bad in ["src=", "href=", "@import", "url(", "fetch("] {
        assert!(!html.contains(bad), "replay.html refers out: {bad}");
    }
    assert_eq!(
        html.matches("http").count(),
        html.matches("http://www.w3.org/2000/svg").count()
    );
    let summary = summary(&out);
    let ticks = summary["ticks"].as_u64().unwrap() as usize;
    let t = replay_array(&html, "ticks");
    assert_eq!(t.len(), ticks + 1);
    assert_eq!(t.last().unwrap(), &ticks.to_string());
    // The readings are the trajectory's, in millimetres.
    let r = replay_array(&html, "r");
    assert_eq!(r.len(), (ticks + 1) * 24);
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    for (k, line) in text.lines().skip(1).enumerate().step_by(50) {
        let fields: Vec<&str> = line.split(',').collect();
        for (j, f) in fields[fields.len() - 24..].iter().enumerate() {
            let mm = match f.parse::<f64>() {
                Ok(d) => ((d * 1000.0).round() as i64).to_string(),
                Err(_) => "-1".to_string(),
            };
            assert_eq!(r[k * 24 + j], mm, "tick {k} ray {j}");
        }
    }
    // The events are all there: hits, leaves and the reversal of this run.
    let e = replay_array(&html, "e");
    let count = |bit: u32| {
        e.iter()
            .filter(|v| v.parse::<u32>().unwrap() & bit != 0)
            .count()
    };
    assert_eq!(count(1) as u64, summary["hits"].as_u64().unwrap());
    assert_eq!(count(2) as u64, summary["leaves"].as_u64().unwrap());
    assert_eq!(count(4) as u64, summary["reversals"].as_u64().unwrap());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn gif_writes_a_looping_animation_of_the_run() {
    let out = tmp("gif");
    let gif = out.with_extension("gif");
    run(
        &repo("examples/maps/reversal.toml"),
        "alg2",
        &out,
        &["--gif", gif.to_str().unwrap()],
    );
    let bytes = std::fs::read(&gif).unwrap();
    assert!(bytes.starts_with(b"GIF89a"));
    assert!(
        bytes.windows(11).any(|w| w == b"NETSCAPE2.0"),
        "the animation loops"
    );
    let mut decoder = gif::DecodeOptions::new()
        .read_info(std::io::Cursor::new(&bytes))
        .unwrap();
    let mut frames = Vec::new();
    while let Some(f) = decoder.read_next_frame().unwrap() {
        frames.push((f.buffer.to_vec(), f.delay));
    }
    let ticks = summary(&out)["ticks"].as_u64().unwrap() as usize;
    // At most 300 frames at the run's pace (every third tick of 610 here, 0.3 s apart).
    assert!(
        frames.len() > 100 && frames.len() <= 301,
        "{} frames",
        frames.len()
    );
    assert_eq!(
        frames.len(),
        (ticks + 1).div_ceil(3) + 1,
        "every third sample, and the last"
    );
    assert_eq!(frames[1].1, 30);
    assert_eq!(
        frames.last().unwrap().1,
        200,
        "the last frame is held for 2 s"
    );
    assert_ne!(frames[0].0, frames[frames.len() / 2].0, "the robot moves");
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&gif);
}

#[test]
fn gif_must_name_a_gif_file() {
    let out = tmp("gif-name");
    let o = bugnav(&[
        "run",
        "--map",
        &repo("examples/maps/reversal.toml"),
        "--algo",
        "alg2",
        "--out",
        out.to_str().unwrap(),
        "--gif",
        "anim.png",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.trim(),
        "error: --gif anim.png: the file name must end in .gif"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn a_re_run_of_a_study_row_writes_its_replay_and_rays_and_the_sweep_s_trajectory() {
    let (results, root) = (tmp("rerun-results"), tmp("rerun-replay"));
    ok(&bugnav(&[
        "sweep",
        &repo("examples/studies/smoke.toml"),
        "--out",
        results.to_str().unwrap(),
        "--trajectories",
    ]));
    for id in ["17", "250"] {
        let (with, without) = (root.join(id), root.join(format!("{id}-no-rays")));
        for (out, extra) in [(&with, None), (&without, Some("--no-rays"))] {
            let mut args = vec![
                "run",
                "--from",
                results.to_str().unwrap(),
                "--episode",
                id,
                "--out",
                out.to_str().unwrap(),
            ];
            args.extend(extra);
            let text = ok(&bugnav(&args));
            assert!(text.contains("reproduced exactly"), "{text}");
        }
        // Without the ray columns, the trajectory is the sweep's file byte for byte.
        let swept = results.join(format!(
            "trajectories/episode_{:06}.csv",
            id.parse::<u32>().unwrap()
        ));
        assert_eq!(
            std::fs::read(without.join("trajectory.csv")).unwrap(),
            std::fs::read(&swept).unwrap()
        );
        // With them: the wedge robot's 24 columns, and a replay of every tick.
        let text = std::fs::read_to_string(with.join("trajectory.csv")).unwrap();
        assert!(text.lines().next().unwrap().ends_with(",ray_22,ray_23"));
        let html = std::fs::read_to_string(with.join("replay.html")).unwrap();
        assert_eq!(replay_array(&html, "ticks").len(), text.lines().count() - 1);
        assert_eq!(
            replay_array(&html, "r").len(),
            (text.lines().count() - 1) * 24
        );
    }
    let _ = std::fs::remove_dir_all(&results);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn noise_runs_the_episode_with_a_study_s_noise_levels() {
    let root = tmp("run-noise");
    let map = repo("examples/maps/reversal.toml");
    let drift = ["--noise", "odometry_sigma=0.05, distance_sigma=1"];
    let (a, b, quiet) = (root.join("a"), root.join("b"), root.join("quiet"));
    run(&map, "alg2", &a, &drift);
    run(&map, "alg2", &b, &drift);
    run(&map, "alg2", &quiet, &[]);
    let read = |d: &Path| std::fs::read(d.join("trajectory.csv")).unwrap();
    assert_eq!(read(&a), read(&b), "the same seed draws the same noise");
    assert_ne!(read(&a), read(&quiet));
    let s = summary(&a);
    assert_eq!(s["noise"]["odometry_sigma"], 0.05);
    assert_eq!(s["noise"]["distance_sigma"], 1.0);
    assert_eq!(s["noise"]["range_sigma"], 0.0);
    assert!(summary(&quiet).get("noise").is_none());
    // Bad levels: one line naming the flag, and nothing written.
    let bad = root.join("bad");
    for (noise, says) in [
        ("odometry=0.1", "unknown noise 'odometry'"),
        (
            "range_dropout=2",
            "noise.range_dropout: must be a probability in [0, 1]",
        ),
        (
            "odometry_sigma=0.1,velocity_sigma=0.1",
            "exclude each other",
        ),
        ("false_positive=0.1", "false_positive: use --false-positive"),
        ("distance_sigma", "expected KEY=VALUE"),
        (
            "distance_sigma=1,distance_sigma=2",
            "distance_sigma is given twice",
        ),
        ("distance_sigma=nan", "distance_sigma: not a finite number"),
    ] {
        let o = bugnav(&[
            "run",
            "--map",
            &map,
            "--algo",
            "alg2",
            "--out",
            bad.to_str().unwrap(),
            "--noise",
            noise,
        ]);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        let first = err.lines().next().unwrap();
        assert!(
            first.contains("--noise") && first.contains(says),
            "{noise}: {err}"
        );
        assert!(!bad.exists(), "nothing written");
    }
    let _ = std::fs::remove_dir_all(&root);
}
