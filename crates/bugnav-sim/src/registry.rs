//! The behaviours `bugnav` knows by name.
//!
//! To add one: implement [`bugnav_core::Controller`] in a file of its own and add an
//! [`AlgorithmInfo`] line to [`ALGORITHMS`]. Nothing else needs to change: the CLI's
//! `--algo`, `bugnav algos` and the studies all read this table.

use bugnav_core::Controller;
use bugnav_core::algorithms::wf::WallFollowOnly;
use thiserror::Error;

/// A controller for one run, ready to be stepped by the simulator.
pub type BoxedController = Box<dyn Controller + Send>;

/// One registered behaviour.
#[derive(Clone, Copy, Debug)]
pub struct AlgorithmInfo {
    /// The name used on the command line and in study files.
    pub name: &'static str,
    /// A one-line description.
    pub summary: &'static str,
    /// Builds a fresh controller for one run from its random seed.
    pub build: fn(seed: u64) -> BoxedController,
}

/// Every registered behaviour, in the order `bugnav algos` lists them.
pub const ALGORITHMS: &[AlgorithmInfo] = &[AlgorithmInfo {
    name: "wf",
    summary: "wall following only: turn to the target, drive to the first wall, follow it (left-hand) forever",
    build: |seed| Box::new(WallFollowOnly::as_run(seed)),
}];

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
/// let wf = bugnav_sim::registry::find("wf").unwrap();
/// let _controller = (wf.build)(1);
/// let err = bugnav_sim::registry::find("bug9").unwrap_err();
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
