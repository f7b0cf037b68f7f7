//! Acceptance tests of the wall follower in the mirrored-G map (issue 2; paper Fig. 11a).

use bugnav_core::Side;
use bugnav_core::algorithms::wf::{StartState, WallFollowOnly};
use bugnav_core::wall_follower::{FollowerConstants, WallFollowerParams};
use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, run_episode};
use bugnav_sim::{Map, World};

fn g_map() -> Map {
    Map::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/maps/mirrored_g.toml"
    ))
    .unwrap()
}

fn run(world: &World, side: Side, seconds: f64) -> EpisodeResult {
    let mut wf = WallFollowOnly::new(side, StartState::RotateToGoal, FollowerConstants::WF_ONLY);
    run_episode(
        world,
        &mut wf,
        &EpisodeConfig {
            time_limit: seconds,
            ..EpisodeConfig::default()
        },
    )
}

#[test]
fn wf_follows_the_g_for_200_s_at_d_ref_without_contact_and_comes_back() {
    let world = World::new(g_map());
    let res = run(&world, Side::Left, 200.0);
    assert_eq!(res.ticks, 2000, "{}", res.reason);
    assert_eq!(res.contact_ticks, 0, "the follower touched a wall");

    // Distance from the robot's surface to the nearest wall, on the ticks spent in the
    // along-the-wall state.
    let d_ref = WallFollowerParams::WF_ONLY.d_ref;
    let radius = EpisodeConfig::default().robot.radius;
    let along: Vec<f64> = res
        .trajectory
        .iter()
        .filter(|s| s.state == "wall_following")
        .map(|s| world.wall_clearance(s.pose.position) - radius)
        .collect();
    assert!(
        along.len() > 500,
        "only {} ticks along the wall",
        along.len()
    );
    let within = along.iter().filter(|d| (**d - d_ref).abs() <= 0.15).count();
    let share = within as f64 / along.len() as f64;
    assert!(
        share >= 0.9,
        "only {:.1} % of along-the-wall ticks within d_ref +/- 0.15 m",
        share * 100.0
    );

    // It comes back past where it started following the wall: after going far away,
    // it passes within 0.3 m of its first wall-following position.
    let first = res
        .trajectory
        .iter()
        .position(|s| s.state != "forward" && s.state != "rotate_to_goal")
        .unwrap();
    let p0 = res.trajectory[first].pose.position;
    let far = res.trajectory[first..]
        .iter()
        .position(|s| (s.pose.position - p0).norm() > 4.0)
        .unwrap()
        + first;
    let back = res.trajectory[far..]
        .iter()
        .map(|s| (s.pose.position - p0).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(
        back < 0.3,
        "closest return to the first wall contact point: {back:.3} m"
    );
}

#[test]
fn mirrored_map_and_opposite_side_give_the_mirrored_trajectory() {
    let world = World::new(g_map());
    let mirror = World::new(g_map().mirrored_y());
    let a = run(&world, Side::Left, 200.0);
    let b = run(&mirror, Side::Right, 200.0);
    assert_eq!(a.trajectory.len(), b.trajectory.len());
    let mut worst: f64 = 0.0;
    for (p, q) in a.trajectory.iter().zip(&b.trajectory) {
        let dy = p.pose.position.y + q.pose.position.y;
        let dx = p.pose.position.x - q.pose.position.x;
        worst = worst.max(libm::hypot(dx, dy));
    }
    assert!(
        worst < 0.01,
        "largest deviation from the mirror image: {worst} m"
    );
    let states_differ = a
        .trajectory
        .iter()
        .zip(&b.trajectory)
        .filter(|(p, q)| p.state != q.state)
        .count();
    assert_eq!(states_differ, 0);
}

#[test]
fn same_inputs_same_trajectory() {
    let world = World::new(g_map());
    assert_eq!(run(&world, Side::Left, 60.0), run(&world, Side::Left, 60.0));
}

#[test]
fn each_noise_source_reaches_the_controller() {
    use bugnav_sim::noise::{NoiseModel, OdometryNoise};
    let world = World::new(g_map());
    let run_with = |noise: NoiseModel| {
        let mut wf = WallFollowOnly::new(
            Side::Left,
            StartState::RotateToGoal,
            FollowerConstants::WF_ONLY,
        );
        let cfg = EpisodeConfig {
            time_limit: 60.0,
            noise,
            noise_seed: 9,
            ..EpisodeConfig::default()
        };
        run_episode(&world, &mut wf, &cfg)
    };
    let clean = run_with(NoiseModel::default());
    // Distance-to-target noise: the perceived range departs from the estimate's distance
    // by about sigma; the robot's motion is untouched (WF ignores the range).
    let noisy = run_with(NoiseModel {
        distance_sigma: 2.0,
        ..NoiseModel::default()
    });
    let target = world.map.target_position();
    let dev: Vec<f64> = noisy.trajectory[..600]
        .iter()
        .map(|s| s.range - (target - s.estimate).norm())
        .collect();
    let sd = (dev.iter().map(|d| d * d).sum::<f64>() / dev.len() as f64).sqrt();
    assert!((sd - 2.0).abs() < 0.2, "range noise sd {sd}");
    assert!(
        clean
            .trajectory
            .iter()
            .all(|s| (s.range - (target - s.estimate).norm()).abs() < 1e-12)
    );
    // Odometry noise moves the estimate away from the noise-free one.
    let drift = run_with(NoiseModel {
        odometry: OdometryNoise::AsCoded {
            sigma_per_tick: 0.1,
        },
        ..NoiseModel::default()
    });
    let gap = (drift.trajectory[500].estimate - clean.trajectory[500].estimate).norm();
    assert!(
        gap > 0.5,
        "odometry noise did not reach the estimate ({gap} m)"
    );
    // Range noise changes what the robot does.
    let ranged = run_with(NoiseModel {
        range_sigma: 0.1,
        ..NoiseModel::default()
    });
    assert_ne!(ranged.trajectory, clean.trajectory);
}
