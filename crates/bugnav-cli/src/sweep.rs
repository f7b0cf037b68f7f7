//! `bugnav sweep` and `bugnav study`: run a study, with a progress bar, stoppable with
//! Ctrl-C (finished episodes stay on disk, the files stay valid).

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use bugnav_report::report::{ReportOptions, write_report};
use bugnav_study::merge::merge;
use bugnav_study::output::TrajectoryFormat;
use bugnav_study::presets;
use bugnav_study::runner::{RunOptions, Shard, run_study};
use bugnav_study::study::Study;
use bugnav_study::summary::success_table;

/// `--trajectory-format`: how trajectories are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TrajectoryFormatArg {
    /// CSV, one line a control tick.
    Csv,
    /// Parquet, the same columns, typed.
    Parquet,
}

impl From<TrajectoryFormatArg> for TrajectoryFormat {
    fn from(f: TrajectoryFormatArg) -> TrajectoryFormat {
        match f {
            TrajectoryFormatArg::Csv => TrajectoryFormat::Csv,
            TrajectoryFormatArg::Parquet => TrajectoryFormat::Parquet,
        }
    }
}

/// Flags shared by `sweep` and `study`.
#[derive(Debug, Args)]
pub struct SweepFlags {
    /// Results folder: runs.csv, runs.parquet, study.toml, provenance.json.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Worker threads, for the episodes and (`study`) its report's tests [default: all cores; at most 4 per core]. Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = crate::parse::count)]
    jobs: Option<usize>,
    /// Also write every episode's trajectory to DIR/trajectories/episode_ID.csv (or .parquet, see --trajectory-format).
    #[arg(long)]
    trajectories: bool,
    /// File format of the trajectories written with --trajectories (columns in docs/results.md).
    #[arg(long, value_name = "FORMAT", value_enum, default_value_t = TrajectoryFormatArg::Csv)]
    trajectory_format: TrajectoryFormatArg,
    /// Run only shard K of N: the episodes whose id is K-1 modulo N (join them with `bugnav merge`).
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    /// Discard the results found in DIR and run anew, instead of refusing: another study's, results made from map files that changed since, or this study's complete results.
    #[arg(long)]
    force: bool,
    /// If DIR already holds the complete results of this same study (and shard), print them and exit 0 instead of refusing; for job arrays whose tasks may run again.
    #[arg(long, conflicts_with = "force")]
    if_incomplete: bool,
}

/// Flags of `bugnav merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The merged results folder.
    #[arg(long, value_name = "OUT")]
    out: PathBuf,
    /// The shard folders (from `bugnav sweep --shard K/N`).
    #[arg(required = true)]
    shards: Vec<PathBuf>,
}

/// Flags of `bugnav report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A results folder (from `bugnav sweep`, `bugnav study` or `bugnav merge`).
    dir: PathBuf,
    /// Bootstrap resamples per test.
    #[arg(long, default_value_t = bugnav_report::stats::BOOTSTRAP_RESAMPLES)]
    resamples: u32,
    /// Skip the trajectory figures (they re-run a few episodes).
    #[arg(long)]
    no_trajectories: bool,
    /// Environment of the trajectory figures: an index into each experiment's environments [default: the study's `[report] env`, else 0].
    #[arg(long, value_name = "ID")]
    env: Option<usize>,
    /// Figure formats, comma-separated: svg (always written), pdf (also report/figures/NAME.pdf).
    #[arg(long, value_name = "LIST", default_value = "svg", value_parser = crate::parse::formats)]
    format: crate::parse::Formats,
    /// Threads for the bootstrap tests [default: all cores]. Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = crate::parse::count)]
    jobs: Option<usize>,
}

/// Runs `bugnav report`.
pub fn report(args: &ReportArgs) -> Result<()> {
    let opts = ReportOptions {
        resamples: args.resamples.max(1),
        trajectories: !args.no_trajectories,
        env: args.env,
        pdf: args.format.pdf,
        jobs: args.jobs,
    };
    make_report(&args.dir, &opts)
}

/// Writes the report of a results folder and says where it is.
fn make_report(dir: &std::path::Path, opts: &ReportOptions) -> Result<()> {
    let r = write_report(dir, opts)?;
    println!(
        "report: {} ({} figures, {} tables)",
        r.index.display(),
        r.figures,
        r.tables
    );
    Ok(())
}

/// Runs `bugnav merge`.
pub fn merge_shards(args: &MergeArgs) -> Result<()> {
    let m = merge(&args.out, &args.shards)?;
    println!(
        "merged {} shards: {} episodes into {}",
        m.shards,
        m.episodes,
        args.out.display()
    );
    Ok(())
}

/// Flags of `bugnav sweep`.
#[derive(Debug, Args)]
#[command(
    after_help = "The study file format, with a complete example and every key: docs/study-file.md \
(examples: examples/studies/paper.toml, examples/studies/smoke.toml).\n\
The columns of runs.csv, runs.parquet and the trajectories: docs/results.md."
)]
pub struct SweepArgs {
    /// Study file (TOML; every key in docs/study-file.md, examples in examples/studies/).
    study: PathBuf,
    #[command(flatten)]
    flags: SweepFlags,
}

/// Flags of `bugnav study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Preset: "paper" (the paper's five experiments, 10 025 episodes), "smoke" (300 short
    /// ones), "survey" (every behaviour under every noise of the paper and of the range
    /// sensors, 1 000 maps, about 400 000 episodes; docs/survey-study.md) or
    /// "survey-quick" (the same on its first 100 maps).
    #[arg(value_name = "PRESET")]
    preset: String,
    /// Run K independent map sets of the preset's sizes (new generator seeds for each set:
    /// set k starts 1000 k seeds later); the report pools them and shows the spread across
    /// sets. 1 is the preset as it is.
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = crate::parse::count)]
    scale: usize,
    #[command(flatten)]
    flags: SweepFlags,
}

/// Runs `bugnav sweep`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let study = Study::load(&args.study)?;
    execute(&study, &args.flags)
}

/// Runs `bugnav study`: the preset, then its report.
pub fn study(args: &StudyArgs) -> Result<()> {
    let scale = u32::try_from(args.scale).unwrap_or(u32::MAX);
    let study = presets::preset_scaled(&args.preset, scale)
        .map_err(|e| anyhow::anyhow!("--scale {}: {}", args.scale, e.message))?;
    execute(&study, &args.flags)?;
    let opts = ReportOptions {
        jobs: args.flags.jobs,
        ..ReportOptions::default()
    };
    make_report(&args.flags.out, &opts)
}

fn execute(study: &Study, flags: &SweepFlags) -> Result<()> {
    // Levels an algorithm cannot sense run as the noise-free cells: say so, and carry on
    // (docs/as-run.md section 4.2).
    for w in study.ignored_noise() {
        eprintln!("{w}");
    }
    let jobs = flags
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C is not caught: it ends the process at once.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!(
                "\nstopping: finishing the episodes in progress (Ctrl-C again to quit at once)"
            );
        });
    }
    let shard = flags.shard.unwrap_or(Shard::WHOLE);
    let total = shard.len(study.episodes());
    // On a terminal a bar; elsewhere (a Slurm log, a pipe, CI) a plain line at every
    // tenth of the episodes, so that a batch job's log shows progress.
    let terminal = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    let bar = if terminal {
        ProgressBar::new(total)
    } else {
        ProgressBar::hidden()
    };
    let lines = std::sync::Mutex::new(LogProgress::new(total));
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} episodes  {per_sec}  ETA {eta}  {msg}")
            .expect("valid template"),
    );
    bar.set_message(study.file.name.clone());
    let started = Instant::now();
    let progress = |done: u64, _total: u64| {
        bar.set_position(done);
        if !terminal {
            lines.lock().expect("no poisoning").update(done);
        }
    };
    let summary = run_study(
        study,
        &flags.out,
        &RunOptions {
            jobs,
            shard,
            force: flags.force,
            if_incomplete: flags.if_incomplete,
            trajectories: flags.trajectories.then(|| flags.trajectory_format.into()),
            stop: &stop,
            progress: &progress,
        },
    )
    .with_context(|| format!("study {}", study.file.name))?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    print!("{}", success_table(study, &summary.rows));
    if summary.resumed > 0 {
        println!("resumed: {} episodes were already on disk", summary.resumed);
    }
    let ran = summary.written - summary.resumed;
    let (no_path, envs) = bugnav_study::summary::no_astar_path(&summary.rows);
    if no_path > 0 {
        println!(
            "no A* path: {no_path} episodes in {envs} environments (their length / A* is NaN: left out of the medians, counted in the success rates)"
        );
    }
    println!(
        "{} of {} episodes{} in {wall:.1} s ({:.0} episodes/s, {:.0} simulated s per wall s, {jobs} threads, bookkeeping {:.2} s = {:.1} %); wrote {}",
        summary.written,
        summary.total,
        if shard == Shard::WHOLE {
            String::new()
        } else {
            format!(" of shard {shard}")
        },
        ran as f64 / wall,
        summary.ticks as f64 / 10.0 / wall,
        summary.bookkeeping_s,
        100.0 * summary.bookkeeping_s / wall,
        flags.out.display()
    );
    if summary.written < summary.total {
        eprintln!(
            "stopped early: {} episodes not run; provenance.json says complete: false",
            summary.total - summary.written
        );
        std::process::exit(130);
    }
    Ok(())
}

/// Progress as plain lines on stderr, one at every tenth of the episodes: done/total,
/// the rate of the episodes run now (those recovered from an interrupted run aside) and
/// the time left at that rate.
struct LogProgress {
    total: u64,
    started: Instant,
    /// The episodes already on disk when the sweep started (the first update).
    resumed: Option<u64>,
    /// The next tenth to report, 1 to 10.
    next: u64,
}

impl LogProgress {
    fn new(total: u64) -> Self {
        LogProgress {
            total,
            started: Instant::now(),
            resumed: None,
            next: 1,
        }
    }

    fn update(&mut self, done: u64) {
        let resumed = *self.resumed.get_or_insert(done);
        if self.total == 0 {
            return;
        }
        let mut reached = None;
        while self.next <= 10 && done * 10 >= self.next * self.total {
            reached = Some(self.next);
            self.next += 1;
        }
        // Tenths passed before this run started are not reported.
        if reached.is_none() || done == resumed {
            return;
        }
        let secs = self.started.elapsed().as_secs_f64();
        let rate = (done - resumed) as f64 / secs.max(1e-9);
        let left = (self.total - done) as f64 / rate.max(1e-9);
        eprintln!(
            "progress: {done}/{} episodes ({} %), {rate:.0} episodes/s, ETA {}",
            self.total,
            100 * done / self.total,
            human_duration(left)
        );
    }
}

/// "42 s", "3 min 05 s", "2 h 07 min".
fn human_duration(secs: f64) -> String {
    let s = secs.round() as u64;
    match s {
        0..=59 => format!("{s} s"),
        60..=3599 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}
