//! `bugnav._native`: the Python package's native module (docs/python.md). The Python
//! layer (`python/bugnav/`) wraps these functions with keyword arguments, DataFrames and
//! docstrings; everything here is the same code the `bugnav` command runs.

mod controller;

use std::panic::AssertUnwindSafe;
use std::path::PathBuf;

use bugnav_core::algorithms::common::FalseNegativeModel;
use bugnav_core::real::to_f64;
use bugnav_sim::registry;
use bugnav_sim::sensors::SensorConfig;
use bugnav_sim::{Map, World};
use bugnav_study::output::events_text;
use bugnav_study::runner::{RunOptions, Shard, run_study};
use bugnav_study::study::{NoiseLevels, Study};
use pyo3::create_exception;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

create_exception!(
    _native,
    BugnavError,
    pyo3::exceptions::PyValueError,
    "A bad input (a map, an algorithm name, a parameter, a study) or a failure of a run, with the one-line message the command would print."
);

/// Turns a library error into a `BugnavError` with its chain of causes on one line.
fn err(e: impl std::fmt::Display) -> PyErr {
    BugnavError::new_err(e.to_string().replace('\n', " "))
}

fn anyhow_err(e: anyhow::Error) -> PyErr {
    err(format!("{e:#}"))
}

/// Runs `f` with the interpreter released, so that the worker threads can call Python
/// controllers; a Python controller's exception comes back as itself.
fn released<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    controller::take_failure();
    let result = py.detach(|| std::panic::catch_unwind(AssertUnwindSafe(f)));
    let failure = controller::take_failure();
    match (result, failure) {
        (_, Some(e)) => Err(e),
        (Ok(v), None) => Ok(v),
        (Err(payload), None) => {
            let what = payload
                .downcast_ref::<controller::PythonRaised>()
                .map(|r| r.0.clone())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "a panic".to_string());
            Err(PyRuntimeError::new_err(format!("bugnav failed: {what}")))
        }
    }
}

/// A map: walls, start and target.
#[pyclass(module = "bugnav", name = "Map", frozen)]
struct PyMap {
    map: Map,
    /// The file it was read from (or `generated:SEED`), as summaries name it.
    source: String,
}

#[pymethods]
impl PyMap {
    /// The map's name.
    #[getter]
    fn name(&self) -> &str {
        &self.map.name
    }

    /// The file it was read from, or `generated:SEED`.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// The start position (x, y), m.
    #[getter]
    fn start(&self) -> (f64, f64) {
        let p = self.map.start_position();
        (p.x, p.y)
    }

    /// The target position (x, y), m.
    #[getter]
    fn target(&self) -> (f64, f64) {
        let p = self.map.target_position();
        (p.x, p.y)
    }

    /// Number of walls (boxes and segments).
    #[getter]
    fn walls(&self) -> usize {
        self.map.walls.len()
    }

    /// The map as an SVG picture (walls, start, target).
    fn to_svg(&self) -> String {
        bugnav_viz::Picture::new(&self.map, &self.map.name).render()
    }

    /// Jupyter's rich display: the SVG picture.
    fn _repr_svg_(&self) -> String {
        self.to_svg()
    }

    /// The map in bugnav's TOML format.
    fn to_toml(&self) -> String {
        self.map.to_toml()
    }

    /// Writes the map to `path` in the format its extension names (.toml, .yaml, .png,
    /// .pgm, .svg, .argos), rasters at `resolution` m per pixel; returns the files written.
    #[pyo3(signature = (path, resolution = 0.1))]
    fn save(&self, path: PathBuf, resolution: f64) -> PyResult<Vec<PathBuf>> {
        bugnav_cli::env::write_map(&path, &self.map, resolution, &[]).map_err(anyhow_err)
    }

    fn __repr__(&self) -> String {
        let (s, t) = (self.start(), self.target());
        format!(
            "Map(name={:?}, walls={}, start=({:.2}, {:.2}), target=({:.2}, {:.2}))",
            self.map.name,
            self.map.walls.len(),
            s.0,
            s.1,
            t.0,
            t.1
        )
    }
}

/// `load_map(path, flags)`: `flags` are `bugnav run`'s map-reading flags.
#[pyfunction]
fn load_map(path: PathBuf, flags: Vec<String>) -> PyResult<PyMap> {
    let map = bugnav_cli::maps::load_with_flags(&path, &flags).map_err(anyhow_err)?;
    Ok(PyMap {
        map,
        source: path.display().to_string(),
    })
}

/// `generate_map(flags)`: `flags` are `bugnav env generate`'s, `--seed` among them.
#[pyfunction]
fn generate_map(seed: u64, flags: Vec<String>) -> PyResult<PyMap> {
    let mut all = vec!["--seed".to_string(), seed.to_string()];
    all.extend(flags);
    let map = bugnav_cli::env::generate_with_flags(&all).map_err(anyhow_err)?;
    Ok(PyMap {
        map,
        source: format!("generated:{seed}"),
    })
}

/// The noise levels of a `noise` dict (given as JSON), checked as a study checks them.
fn noise_levels(json: &str) -> PyResult<NoiseLevels> {
    let levels: NoiseLevels = serde_json::from_str(json).map_err(|e| err(format!("noise: {e}")))?;
    levels.check("noise").map_err(err)?;
    Ok(levels)
}

/// One episode: (summary.json's text, the trajectory's columns, run.svg's text).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (map, algorithm, seed, noise_json, time_limit, goal_radius, tick_rate, sensor, fn_model))]
fn run<'py>(
    py: Python<'py>,
    map: &PyMap,
    algorithm: &str,
    seed: u64,
    noise_json: &str,
    time_limit: f64,
    goal_radius: f64,
    tick_rate: f64,
    sensor: Option<&str>,
    fn_model: &str,
) -> PyResult<(String, Bound<'py, PyDict>, String)> {
    let algo = registry::find(algorithm).map_err(|e| err(format!("algorithm: {e}")))?;
    let asked = sensor
        .map(SensorConfig::parse)
        .transpose()
        .map_err(|e| err(format!("sensor: {e}")))?;
    let sensor = registry::sensor_for(algo, asked).map_err(|e| err(format!("sensor: {e}")))?;
    for (what, v) in [
        ("time_limit", time_limit),
        ("goal_radius", goal_radius),
        ("tick_rate", tick_rate),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(err(format!("{what}: must be finite and > 0, found {v}")));
        }
    }
    bugnav_cli::run::check_ticks(time_limit, tick_rate).map_err(anyhow_err)?;
    let fn_model = match fn_model {
        "per-segment" => FalseNegativeModel::PerSegment,
        "per-tick" => FalseNegativeModel::PerTick,
        other => {
            return Err(err(format!(
                "fn_model: '{other}' is not per-segment or per-tick"
            )));
        }
    };
    let levels = noise_levels(noise_json)?;
    let world = World::new(map.map.clone());
    let spec = bugnav_cli::run::RunSpec {
        map: map.source.clone(),
        world: &world,
        algo,
        sensor,
        seed,
        time_limit,
        goal_radius,
        tick_rate,
        levels,
        fn_model,
    };
    let angles = spec.ray_angles();
    let rays = angles.len();
    let mut readings: Vec<f64> = Vec::new();
    let res = released(py, || {
        spec.run(true, &mut |_, seen| {
            readings.extend((0..rays).map(|j| {
                seen.get(j)
                    .and_then(|r| r.distance())
                    .map_or(f64::NAN, to_f64)
            }))
        })
    })?;
    let summary = spec.summary_json(&res);
    let mut pic = bugnav_cli::run::PictureData::new(res.trajectory.len() as u64);
    for p in &res.trajectory {
        pic.add(p);
    }
    let svg = pic.render(&world.map, &spec.title(&res));
    let cols = PyDict::new(py);
    let t = &res.trajectory;
    let floats = |f: &dyn Fn(&bugnav_sim::episode::Sample) -> f64| -> Vec<u8> {
        t.iter().flat_map(|p| f(p).to_le_bytes()).collect()
    };
    let ints = |f: &dyn Fn(&bugnav_sim::episode::Sample) -> i64| -> Vec<u8> {
        t.iter().flat_map(|p| f(p).to_le_bytes()).collect()
    };
    cols.set_item("tick", PyBytes::new(py, &ints(&|p| i64::from(p.tick))))?;
    for (name, col) in [
        ("time_s", floats(&|p| p.time)),
        ("x", floats(&|p| p.pose.position.x)),
        ("y", floats(&|p| p.pose.position.y)),
        ("heading", floats(&|p| p.pose.heading)),
        ("est_x", floats(&|p| p.estimate.x)),
        ("est_y", floats(&|p| p.estimate.y)),
        ("range", floats(&|p| p.range)),
    ] {
        cols.set_item(name, PyBytes::new(py, &col))?;
    }
    cols.set_item("state", PyList::new(py, t.iter().map(|p| p.state))?)?;
    cols.set_item("events", PyList::new(py, t.iter().map(events_text))?)?;
    cols.set_item("v_cmd", PyBytes::new(py, &floats(&|p| to_f64(p.cmd.v))))?;
    cols.set_item("w_cmd", PyBytes::new(py, &floats(&|p| to_f64(p.cmd.w))))?;
    cols.set_item(
        "blocked",
        PyBytes::new(py, &ints(&|p| i64::from(p.blocked))),
    )?;
    // The ray columns of `bugnav run`'s trajectory: NaN where nothing was read.
    for j in 0..rays {
        let col: Vec<u8> = (0..t.len())
            .flat_map(|i| readings[i * rays + j].to_le_bytes())
            .collect();
        cols.set_item(format!("ray_{j}"), PyBytes::new(py, &col))?;
    }
    Ok((summary, cols, svg))
}

/// Runs a study (a file, or the TOML text of one with `base` for its relative folders)
/// into `out`: (episodes written, episodes in all).
#[pyfunction]
#[pyo3(signature = (path, toml_text, base, out, jobs, trajectories, force))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    path: Option<PathBuf>,
    toml_text: Option<String>,
    base: PathBuf,
    out: PathBuf,
    jobs: Option<usize>,
    trajectories: bool,
    force: bool,
) -> PyResult<(u64, u64)> {
    let study = match (path, toml_text) {
        (Some(p), _) => Study::load(&p),
        (None, Some(text)) => Study::from_toml(&text, "study", &base),
        (None, None) => return Err(err("sweep: a study file or a study dict is needed")),
    }
    .map_err(err)?;
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let progress = |_: u64, _: u64| {
        // Ctrl-C in Python (a KeyboardInterrupt) stops the sweep after the episodes under
        // way, as it stops the command; what is finished stays on disk.
        Python::attach(|py| {
            if let Err(e) = py.check_signals() {
                controller::record_failure(e);
            }
        });
    };
    let summary = released(py, || {
        run_study(
            &study,
            &out,
            &RunOptions {
                jobs,
                shard: Shard::WHOLE,
                force,
                if_incomplete: false,
                trajectories: trajectories.then_some(bugnav_study::output::TrajectoryFormat::Csv),
                stop: &controller::ABORT,
                progress: &progress,
            },
        )
    })?
    .map_err(err)?;
    Ok((summary.written, summary.total))
}

/// The TOML text of a study given as JSON (a dict in Python).
#[pyfunction]
fn study_toml(json: &str) -> PyResult<String> {
    let value: serde_json::Value =
        serde_json::from_str(json).map_err(|e| err(format!("study: {e}")))?;
    toml::to_string(&value).map_err(|e| err(format!("study: {e}")))
}

/// Writes DIR/report/index.html; returns its path.
#[pyfunction]
#[pyo3(signature = (dir, resamples, trajectories))]
fn report(
    py: Python<'_>,
    dir: PathBuf,
    resamples: Option<u32>,
    trajectories: bool,
) -> PyResult<PathBuf> {
    let opts = bugnav_report::report::ReportOptions {
        resamples: resamples
            .unwrap_or(bugnav_report::stats::BOOTSTRAP_RESAMPLES)
            .max(1),
        trajectories,
        ..Default::default()
    };
    let r = released(py, || bugnav_report::report::write_report(&dir, &opts))?.map_err(err)?;
    Ok(r.index)
}

/// The registry: (name, summary, default sensor, state bytes or None).
#[pyfunction]
fn algorithms() -> Vec<(&'static str, &'static str, String, Option<usize>)> {
    registry::ALGORITHMS
        .iter()
        .map(|a| {
            (
                a.name,
                a.summary,
                a.robot.default_sensor().to_string(),
                bugnav_core::algorithms::state_bytes(a.name),
            )
        })
        .collect()
}

/// The `bugnav` command, with Python controllers available: its exit status.
#[pyfunction]
fn cli(py: Python<'_>, argv: Vec<String>) -> PyResult<i32> {
    match released(py, || bugnav_cli::main_from(argv)) {
        Ok(status) => Ok(status),
        Err(e) => {
            // One line, as the command's own errors.
            eprintln!("error: {}", e.to_string().replace('\n', " "));
            Ok(1)
        }
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    controller::install_panic_hook();
    registry::set_resolver(controller::resolve);
    m.add("BugnavError", m.py().get_type::<BugnavError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("NOISE_AXES", bugnav_study::study::AXES.to_vec())?;
    m.add_class::<PyMap>()?;
    m.add("Observation", controller::observation_type(m.py()))?;
    m.add_function(wrap_pyfunction!(load_map, m)?)?;
    m.add_function(wrap_pyfunction!(generate_map, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(study_toml, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms, m)?)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    Ok(())
}
