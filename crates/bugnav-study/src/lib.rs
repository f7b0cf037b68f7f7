//! # bugnav-study: studies, sweeps and their results
//!
//! - [`study`]: the study file (TOML): experiments, environments, noise axes, trials,
//!   validated before anything runs, and the canonical order of its episodes;
//! - [`runner`]: the parallel sweep, deterministic whatever the thread count, stoppable;
//! - [`row`], [`output`]: one row per episode, written to `runs.csv` and `runs.parquet`;
//! - [`merge`]: joining the shards of a sweep;
//! - [`numtext`]: numbers as the results files write them, fast (`Display`'s text);
//! - [`folder`]: the results folder: its lock, durable renames, `provenance.json`;
//! - [`summary`]: success rates per experiment, algorithm and noise level, as text;
//! - [`presets`]: the paper's five experiments and a small smoke study, built in.
//!
//! It drives the simulator and the environments, and knows nothing of terminals: the
//! progress display and Ctrl-C handling are the caller's.
#![deny(missing_docs)]

pub mod folder;
pub mod merge;
pub mod numtext;
pub mod output;
pub mod presets;
pub mod row;
pub mod runner;
pub mod study;
pub mod summary;
