//! `bugnav`: the command-line program. Thin glue: it parses flags, calls the libraries
//! and writes files; all behaviour lives in `bugnav-core` and `bugnav-sim`.
//!
//! A library as well as the binary, so that the Python package's `bugnav` command is
//! this same program ([`main_from`]), with Python controllers resolvable by name.

pub mod env;
pub mod maps;
mod parse;
mod rerun;
pub mod run;
pub mod sweep;
pub mod web;

use clap::{Parser, Subcommand};

/// bugnav: simulate and compare bug algorithms for robot navigation
/// (McGuire, de Croon and Tuyls, "A Comparative Study of Bug Algorithms for Robot
/// Navigation").
#[derive(Debug, Parser)]
#[command(name = "bugnav", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate one robot in one map and write its trajectory, summary and picture.
    Run(run::RunArgs),
    /// List the behaviours, one line each.
    Algos,
    /// Run a study file: every episode of its experiments, in parallel, to runs.csv and runs.parquet.
    Sweep(sweep::SweepArgs),
    /// Run a built-in study: `paper` (the paper's five experiments), `smoke`, `survey` or
    /// `survey-quick` (every behaviour under every noise).
    Study(sweep::StudyArgs),
    /// Join the shard folders of a sweep (`sweep --shard K/N`) into one results folder.
    Merge(sweep::MergeArgs),
    /// Write DIR/report/index.html: the statistics and figures of a results folder, beside the paper's.
    Report(sweep::ReportArgs),
    /// Write the simulator in the browser: one page, opened from a file (docs/web.md).
    Web(web::WebArgs),
    /// Environments: generate (the paper's Fig. 9 generator), convert between formats, A* optimum.
    #[command(subcommand)]
    Env(env::EnvCommand),
}

/// Runs the program on `args` (the program's name first, as `std::env::args_os` gives
/// them) and returns its exit status. Help, versions and flag errors are printed and
/// exit as clap does.
///
/// ```no_run
/// let status = bugnav_cli::main_from(["bugnav", "algos"]);
/// assert_eq!(status, 0);
/// ```
pub fn main_from<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = Cli::parse_from(args);
    let result = match cli.command {
        Command::Run(args) => run::run(&args),
        Command::Env(cmd) => env::run(&cmd),
        Command::Sweep(args) => sweep::sweep(&args),
        Command::Study(args) => sweep::study(&args),
        Command::Merge(args) => sweep::merge_shards(&args),
        Command::Report(args) => sweep::report(&args),
        Command::Web(args) => web::web(&args),
        Command::Algos => {
            // Name, the state's size (the memory it needs on a robot), its default
            // sensor (docs/survey.md, "The two sensors"), summary.
            for a in bugnav_sim::registry::ALGORITHMS {
                let bytes = bugnav_core::algorithms::state_bytes(a.name)
                    .map_or("-".to_string(), |b| format!("{b} B"));
                let sensor = a.robot.default_sensor().to_string();
                println!("{:<16} {:>6}  {:<9} {}", a.name, bytes, sensor, a.summary);
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            // One line: the chain of causes, outermost first.
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            1
        }
    }
}

/// The first line of a clap message, without its "error: " (the callers add their own).
fn first_line(message: &str) -> String {
    let line = message.lines().next().unwrap_or_default();
    line.strip_prefix("error: ").unwrap_or(line).to_string()
}
