//! The browser's episode is `bugnav run`'s: the same request gives the same trajectory
//! bit for bit as the command, here natively and in CI's headless Chromium (docs/web.md).

use bugnav_cli::run::RunSpec;
use bugnav_core::algorithms::common::FalseNegativeModel;
use bugnav_sim::registry;
use bugnav_sim::seeds::Fnv1a;
use bugnav_sim::{Map, World};
use bugnav_study::study::NoiseLevels;
use bugnav_wasm::{Request, run};

fn repo(p: &str) -> String {
    format!("{}/../../{p}", env!("CARGO_MANIFEST_DIR"))
}

fn request(map: &str, algorithm: &str, seed: u64) -> Request {
    serde_json::from_value(serde_json::json!({
        "map": std::fs::read_to_string(repo(&format!("examples/maps/{map}"))).unwrap(),
        "algorithm": algorithm,
        "seed": seed,
    }))
    .unwrap()
}

#[test]
fn a_request_runs_bugnav_runs_episode() {
    // The page's noise sliders: odometry drift, distance noise, false positives.
    let noisy = NoiseLevels {
        odometry_sigma: 0.05,
        distance_sigma: 1.0,
        false_positive: 0.001,
        ..NoiseLevels::default()
    };
    for (map, algo, seed, levels) in [
        ("reversal.toml", "alg2", 0, NoiseLevels::default()),
        ("room_box.toml", "tangentbug", 4, NoiseLevels::default()),
        ("reversal.toml", "alg2", 3, noisy),
        ("mirrored_g.toml", "com1", 5, noisy),
    ] {
        let mut r = request(map, algo, seed);
        r.odometry_sigma = levels.odometry_sigma;
        r.distance_sigma = levels.distance_sigma;
        r.false_positive = levels.false_positive;
        let answer: serde_json::Value = serde_json::from_str(&run(&r).unwrap()).unwrap();
        // `bugnav run --map M --algo A --seed S --noise ... --false-positive P`, as the
        // command runs it.
        let world = World::new(Map::load(repo(&format!("examples/maps/{map}"))).unwrap());
        let algorithm = registry::find(algo).unwrap();
        let spec = RunSpec {
            map: map.into(),
            world: &world,
            algo: algorithm,
            sensor: registry::sensor_for(algorithm, None).unwrap(),
            seed,
            time_limit: 300.0,
            goal_radius: 1.0,
            tick_rate: 10.0,
            levels,
            fn_model: FalseNegativeModel::PerSegment,
        };
        let mut hash = Fnv1a::default();
        let res = spec.run(false, &mut |p, _| {
            for v in [p.pose.position.x, p.pose.position.y, p.pose.heading] {
                hash.add_f64(v);
            }
        });
        let s = &answer["summary"];
        assert_eq!(s["outcome"], res.outcome.as_str(), "{algo} in {map}");
        assert_eq!(s["ticks"], res.ticks, "{algo} in {map}");
        assert_eq!(s["hits"], res.hits, "{algo} in {map}");
        // (Floats parsed back from the JSON text may be off by an ulp: the pose hash is the
        // exact comparison.)
        assert_eq!(
            s["pose_hash"],
            format!("{:016x}", hash.0),
            "{algo} in {map}"
        );
    }
}

#[test]
fn bad_requests_are_one_line_errors() {
    let mut r = request("reversal.toml", "bug9", 0);
    assert!(run(&r).unwrap_err().contains("unknown algorithm 'bug9'"));
    r.algorithm = "tangentbug".into();
    r.sensor = Some("wedge".into());
    assert!(
        run(&r)
            .unwrap_err()
            .contains("needs the omnidirectional ring")
    );
    r.map = Some("name = 3".into());
    r.sensor = None;
    assert!(!run(&r).unwrap_err().contains('\n'));
}

#[test]
fn drawn_walls_and_moved_endpoints_change_the_episode() {
    let plain = request("one_wall.toml", "bug2", 0);
    let mut walled = request("one_wall.toml", "bug2", 0);
    walled.walls = vec![[-3.0, -5.0, -3.0, -1.0]];
    walled.target = Some([3.0, 3.5]);
    let a: serde_json::Value = serde_json::from_str(&run(&plain).unwrap()).unwrap();
    let b: serde_json::Value = serde_json::from_str(&run(&walled).unwrap()).unwrap();
    assert_ne!(a["summary"]["pose_hash"], b["summary"]["pose_hash"]);
    assert_eq!(b["target"][0].as_f64(), Some(3.0));
    assert_eq!(b["target"][1].as_f64(), Some(3.5));
}
