//! Scenario tests of SGBA (single robot, bearing mode) on the full robot, on the small
//! maps in `examples/maps/`.

use bugnav_sim::episode::{EpisodeConfig, EpisodeResult, Outcome, run_episode};
use bugnav_sim::registry::{ControllerParams, find};
use bugnav_sim::{Map, World};

fn run(name: &str) -> EpisodeResult {
    let world = World::new(
        Map::load(format!(
            "{}/../../examples/maps/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    );
    let mut c = find("sgba").unwrap().build(&ControllerParams {
        seed: 42,
        ..ControllerParams::default()
    });
    run_episode(&world, c.as_mut(), &EpisodeConfig::default())
}

#[test]
fn sgba_reaches_the_target_past_one_wall() {
    let res = run("one_wall");
    assert_eq!(res.outcome, Outcome::ReachedGoal, "{}", res.reason);
    assert!(res.hits >= 1 && res.leaves >= 1, "never met the wall");
    assert_eq!(res.contacts, 0, "touched the wall");
}

#[test]
fn sgba_reaches_the_target_around_the_box_in_a_room() {
    let res = run("room_box");
    assert_eq!(res.outcome, Outcome::ReachedGoal, "{}", res.reason);
    assert!(res.hits >= 1 && res.leaves >= 1, "never met the box");
    // One hit, one leave at the box's corner: no circling.
    assert_eq!((res.hits, res.leaves), (1, 1));
}

#[test]
fn sgba_leaves_the_cup_by_reversing_its_side() {
    // In the cup of com_trap, the robot ends up behind its hit point; the loop flag
    // reverses the side at the next hit, and it gets out.
    let res = run("com_trap");
    assert_eq!(res.outcome, Outcome::ReachedGoal, "{}", res.reason);
    assert!(res.reversals >= 1, "reached without reversing");
}
