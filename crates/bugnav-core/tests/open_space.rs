//! Every behaviour reaches a target in open space, driving a point robot integrated in the
//! controllers' own [`Real`]: a check that needs no simulator, so that it runs in both
//! builds (`cargo test -p bugnav-core`, and `--features f32`, where the controllers
//! compute in `f32`; bugnav_core::real).

use bugnav_core::algorithms::behaviour::{Algorithm, Behaviour, BuildParams};
use bugnav_core::algorithms::common::RecognitionFailures;
use bugnav_core::real::{self, Real};
use bugnav_core::sensors::{OMNI_DEFAULT_RAYS, Range, Scan};
use bugnav_core::{BeaconReading, Controller, Observation, TargetReading, Vec2};

/// Metres per second (and radians per second) per twist unit: the FootBot's, as the
/// simulator scales commands (bugnav_sim::robot::TWIST_UNIT).
const TWIST_UNIT: Real = 0.343_49;
/// The control tick, s (10 Hz, as run).
const DT: Real = 0.1;
/// Within this distance of the target, m, it is reached: the simulator's goal radius, as
/// run (bugnav_sim::episode::EpisodeConfig; SGBA, which drives straight once within 0.1
/// rad of the target's bearing, passes it up to half a metre off at 5 m).
const GOAL_RADIUS: Real = 1.0;

/// Steps `algorithm` from the origin, heading 0, towards `target` with nothing in range,
/// and returns the tick it came within [`GOAL_RADIUS`], if it did within `max_ticks`.
fn ticks_to_reach(algorithm: Algorithm, target: Vec2, max_ticks: u32) -> Option<u32> {
    let params = BuildParams {
        seed: 3,
        recognition: RecognitionFailures::NONE,
        tick_rate: 1.0 / DT,
    };
    let mut behaviour = Behaviour::build(algorithm, &params);
    let ring = [Range::OutOfRange; OMNI_DEFAULT_RAYS];
    let ring: &[Range] = if algorithm.needs_ring() { &ring } else { &[] };
    let (mut position, mut heading) = (Vec2::ZERO, 0.0 as Real);
    for tick in 0..max_ticks {
        let rel = target - position;
        if rel.norm() < GOAL_RADIUS {
            return Some(tick);
        }
        let local = rel.rotated(-heading);
        let bearing = real::atan2(local.y, local.x);
        let obs = Observation {
            tick,
            scan: Scan::open(),
            ring,
            heading,
            position,
            target: TargetReading {
                rel,
                range: rel.norm(),
                bearing,
            },
            beacon: BeaconReading {
                intensity: BeaconReading::intensity_at(rel.norm()),
                bearing,
            },
        };
        let cmd = behaviour.step(&obs);
        assert!(
            cmd.v.is_finite() && cmd.w.is_finite(),
            "{algorithm:?} at tick {tick}"
        );
        position = position + Vec2::from_angle(heading) * (cmd.v * TWIST_UNIT * DT);
        heading = bugnav_core::geometry::wrap_angle(heading + cmd.w * TWIST_UNIT * DT);
    }
    None
}

#[test]
fn every_behaviour_but_the_random_walk_reaches_a_target_in_open_space() {
    // 5 m away, behind on the left: each has to turn first.
    let target = Vec2::new(-3.0, 4.0);
    for algorithm in Algorithm::ALL {
        if algorithm == Algorithm::RandomWalk {
            continue; // it wanders by design
        }
        let ticks = ticks_to_reach(algorithm, target, 3000);
        assert!(
            ticks.is_some(),
            "{} did not reach the target",
            algorithm.name()
        );
    }
}

#[test]
fn the_controllers_float_is_the_feature_s() {
    let size = if cfg!(feature = "f32") { 4 } else { 8 };
    assert_eq!(size_of::<Real>(), size);
    assert_eq!(size_of::<bugnav_core::Twist>(), 2 * size);
}
