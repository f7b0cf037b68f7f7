//! The behaviours `bugnav` knows by name.
//!
//! To add one: implement [`bugnav_core::Controller`] in a file of its own and add an
//! [`AlgorithmInfo`] line to [`ALGORITHMS`]. Nothing else needs to change: the CLI's
//! `--algo`, `bugnav algos` and the studies all read this table.

use bugnav_core::Controller;
use bugnav_core::algorithms::common::RecognitionFailures;
use bugnav_core::algorithms::{
    alg1::Alg1, alg2::Alg2, bug2::Bug2, com::Com, com1, wf::WallFollowOnly,
};
use thiserror::Error;

/// A controller for one run, ready to be stepped by the simulator.
pub type BoxedController = Box<dyn Controller + Send>;

/// What a controller is built from, for one run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerParams {
    /// Seed of the controller's own random streams (RANSAC, recognition failures).
    pub seed: u64,
    /// Hit-point recognition failures (used by Alg1 and Alg2).
    pub recognition: RecognitionFailures,
}

/// One registered behaviour.
#[derive(Clone, Copy, Debug)]
pub struct AlgorithmInfo {
    /// The name used on the command line and in study files.
    pub name: &'static str,
    /// A one-line description.
    pub summary: &'static str,
    /// Builds a fresh controller for one run.
    pub build: fn(&ControllerParams) -> BoxedController,
}

/// Every registered behaviour, in the order `bugnav algos` lists them.
pub const ALGORITHMS: &[AlgorithmInfo] = &[
    AlgorithmInfo {
        name: "wf",
        summary: "wall following only: turn to the target, drive to the first wall, follow it (left-hand) forever",
        build: |p| Box::new(WallFollowOnly::as_run(p.seed)),
    },
    AlgorithmInfo {
        name: "com",
        summary: "Com: head for the target; follow a wall until the way towards the target is free; no memory",
        build: |p| Box::new(Com::as_run(p.seed)),
    },
    AlgorithmInfo {
        name: "com1",
        summary: "Com1 (Class1): as Com, but leave only closer to the target than at the last hit point",
        build: |p| Box::new(com1::as_run(p.seed)),
    },
    AlgorithmInfo {
        name: "bug2",
        summary: "Bug2: follow a wall until back on the start-target M-line, closer than at the hit point",
        build: |p| Box::new(Bug2::as_run(p.seed)),
    },
    AlgorithmInfo {
        name: "alg1",
        summary: "Alg1: Bug2 that reverses its wall-following direction at a stored hit point",
        build: |p| Box::new(Alg1::as_run(p.recognition, p.seed)),
    },
    AlgorithmInfo {
        name: "alg2",
        summary: "Alg2: Com1 that reverses its wall-following direction at a stored hit point",
        build: |p| Box::new(Alg2::as_run(p.recognition, p.seed)),
    },
];

/// An `--algo` name that is not registered.
#[derive(Debug, Error)]
#[error("unknown algorithm '{name}'; valid names: {}", valid_names().join(", "))]
pub struct UnknownAlgorithm {
    /// The name asked for.
    pub name: String,
}

/// The registered names.
pub fn valid_names() -> Vec<&'static str> {
    ALGORITHMS.iter().map(|a| a.name).collect()
}

/// Looks a behaviour up by name.
///
/// ```
/// use bugnav_sim::registry::{find, ControllerParams};
/// let wf = find("wf").unwrap();
/// let _controller = (wf.build)(&ControllerParams::default());
/// let err = find("bug9").unwrap_err();
/// assert!(err.to_string().contains("wf"));
/// ```
pub fn find(name: &str) -> Result<&'static AlgorithmInfo, UnknownAlgorithm> {
    ALGORITHMS
        .iter()
        .find(|a| a.name == name)
        .ok_or_else(|| UnknownAlgorithm {
            name: name.to_string(),
        })
}
