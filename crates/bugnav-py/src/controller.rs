//! Python controllers: a Python class with `step(self, obs) -> (v, omega)`, run by the
//! simulator like any built-in behaviour (docs/python.md, "Controllers in Python").
//!
//! A class is named `py:module.path:ClassName` (or registered under such a name by the
//! package when a class object is passed). [`resolve`] is installed as the registry's
//! resolver, so study files, `bugnav sweep`, `bugnav report` and `run --from` find these
//! names as they find the built-in ones. Each episode gets a fresh instance, made by the
//! package's `bugnav._controllers.instantiate(name, seed)`, which also gives it its
//! random generator (seeded from the episode's controller seed).

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock};

use bugnav_core::real::{from_f64, to_f64};
use bugnav_core::{Controller, Events, Observation, Range, Twist};
use bugnav_sim::registry::{
    AlgorithmInfo, BoxedController, Builder, ControllerParams, EXTERNAL_PREFIX, ExternalBuilder,
    NoiseInput, Robot,
};
use bugnav_sim::robot::TWIST_UNIT;
use bugnav_sim::sensors::SensorConfig;
use pyo3::buffer::PyBuffer;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use pyo3::{PyTypeInfo, intern};

/// What a Python controller sees in one tick: SI units, angles in rad, the robot's frame
/// for bearings. The object and its `ranges` array are rewritten every tick: copy what
/// you keep.
#[pyclass(module = "bugnav", name = "Observation")]
pub struct PyObservation {
    /// Control tick, from 0.
    #[pyo3(get)]
    tick: u32,
    /// The range readings, m (numpy float64 array; `inf` where nothing is in range):
    /// the 24 rays of the paper's robot, or the N rays of the ring.
    #[pyo3(get)]
    ranges: Py<PyAny>,
    /// The direction of each ray in the robot's frame, rad (numpy array).
    #[pyo3(get)]
    ray_angles: Py<PyAny>,
    /// Distance to the target as perceived, m.
    #[pyo3(get)]
    target_range: f64,
    /// Bearing of the target from the heading, rad, in (-pi, pi].
    #[pyo3(get)]
    target_bearing: f64,
    /// Target minus estimated position, world x, m.
    #[pyo3(get)]
    target_dx: f64,
    /// Target minus estimated position, world y, m.
    #[pyo3(get)]
    target_dy: f64,
    /// Estimated position (odometry), world x, m.
    #[pyo3(get)]
    x: f64,
    /// Estimated position (odometry), world y, m.
    #[pyo3(get)]
    y: f64,
    /// Heading, rad, in (-pi, pi].
    #[pyo3(get)]
    heading: f64,
    /// The target beacon's intensity, 1 / (1 + d^2) of the true range (IBug's sensor).
    #[pyo3(get)]
    beacon_intensity: f64,
    /// The beacon's bearing from the true pose, rad.
    #[pyo3(get)]
    beacon_bearing: f64,
}

#[pymethods]
impl PyObservation {
    fn __repr__(&self) -> String {
        format!(
            "Observation(tick={}, target_range={:.3}, target_bearing={:.3}, x={:.3}, y={:.3}, heading={:.3})",
            self.tick, self.target_range, self.target_bearing, self.x, self.y, self.heading
        )
    }
}

/// Set when a Python controller raises: the sweep in progress stops after the episodes
/// under way ([`take_failure`] hands the exception to the caller).
pub static ABORT: AtomicBool = AtomicBool::new(false);

/// The first exception a Python controller raised since the last [`take_failure`].
static FAILURE: Mutex<Option<PyErr>> = Mutex::new(None);

/// The payload of the panic that unwinds a simulation out of a failed Python call (the
/// controller interface has no error path): caught by the package's entry points, which
/// raise the stored exception instead.
pub struct PythonRaised(pub String);

/// Records `err` (the first one counts) and stops the sweep in progress.
pub fn record_failure(err: PyErr) {
    let mut slot = FAILURE.lock().unwrap_or_else(|p| p.into_inner());
    if slot.is_none() {
        *slot = Some(err);
    }
    ABORT.store(true, Ordering::SeqCst);
}

/// Records `err`, stops the sweep, and unwinds out of the simulation.
fn fail(err: PyErr, context: String) -> ! {
    let message = format!("{context}: {err}");
    record_failure(err);
    std::panic::panic_any(PythonRaised(message))
}

/// The exception a Python controller raised, if one did (and clears the record).
pub fn take_failure() -> Option<PyErr> {
    ABORT.store(false, Ordering::SeqCst);
    FAILURE.lock().unwrap_or_else(|p| p.into_inner()).take()
}

/// Keeps the default panic message for real panics, and stays quiet for
/// [`PythonRaised`] (the exception itself is raised in Python instead).
pub fn install_panic_hook() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if info.payload().downcast_ref::<PythonRaised>().is_none() {
                previous(info);
            }
        }));
    });
}

/// The state labels seen so far, each kept once for the life of the process (trajectories
/// record `&'static str` labels; a controller has a handful).
fn intern_label(label: &str) -> &'static str {
    static LABELS: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    let mut labels = LABELS.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(l) = labels.iter().find(|l| **l == label) {
        return l;
    }
    let l: &'static str = Box::leak(label.to_string().into_boxed_str());
    labels.push(l);
    l
}

/// One episode's Python controller.
struct PyController {
    name: &'static str,
    obj: Py<PyAny>,
    /// The observation handed to `step`, made on the first tick (when the number of rays
    /// is known) and rewritten every tick after.
    obs: Option<(Py<PyObservation>, PyBuffer<f64>)>,
    values: Vec<f64>,
    /// The instance's `__dict__`, where `self.state = ...` in `step` lands.
    dict: Option<Py<PyDict>>,
    /// Whether the class defines `state`, `events`, `unreachable` (class attributes,
    /// properties, slots).
    on_class: [bool; 3],
    /// The last `state` string and its interned copy.
    state: Option<(Py<PyString>, &'static str)>,
    events: Events,
    unreachable: bool,
    /// Last: dropped after the Python objects above.
    _thread: Option<ThreadState>,
}

impl PyController {
    fn observation<'py>(
        &mut self,
        py: Python<'py>,
        o: &Observation,
    ) -> PyResult<Bound<'py, PyObservation>> {
        self.values.clear();
        let rays: &[Range] = if o.ring.is_empty() {
            &o.scan.rays
        } else {
            o.ring
        };
        self.values.extend(
            rays.iter()
                .map(|r| r.distance().map_or(f64::INFINITY, to_f64)),
        );
        if self.obs.is_none() {
            let numpy = py.import(intern!(py, "numpy"))?;
            let ranges = numpy.call_method1(intern!(py, "zeros"), (self.values.len(),))?;
            let sensor = if o.ring.is_empty() {
                SensorConfig::Wedge
            } else {
                SensorConfig::Omni {
                    rays: rays.len() as u16,
                }
            };
            let angles = sensor.ray_angles();
            let ray_angles = numpy.call_method1(intern!(py, "array"), (angles,))?;
            let buffer = PyBuffer::<f64>::get(&ranges)?;
            let obs = Py::new(
                py,
                PyObservation {
                    tick: 0,
                    ranges: ranges.unbind(),
                    ray_angles: ray_angles.unbind(),
                    target_range: 0.0,
                    target_bearing: 0.0,
                    target_dx: 0.0,
                    target_dy: 0.0,
                    x: 0.0,
                    y: 0.0,
                    heading: 0.0,
                    beacon_intensity: 0.0,
                    beacon_bearing: 0.0,
                },
            )?;
            self.obs = Some((obs, buffer));
        }
        let (obs, buffer) = self.obs.as_ref().expect("made above");
        if buffer.item_count() != self.values.len() {
            return Err(PyTypeError::new_err(
                "the observation's ranges array was resized; copy it instead",
            ));
        }
        buffer.copy_from_slice(py, &self.values)?;
        let bound = obs.bind(py).clone();
        {
            let mut b = bound.borrow_mut();
            b.tick = o.tick;
            b.target_range = to_f64(o.target.range);
            b.target_bearing = to_f64(o.target.bearing);
            b.target_dx = to_f64(o.target.rel.x);
            b.target_dy = to_f64(o.target.rel.y);
            b.x = to_f64(o.position.x);
            b.y = to_f64(o.position.y);
            b.heading = to_f64(o.heading);
            b.beacon_intensity = to_f64(o.beacon.intensity);
            b.beacon_bearing = to_f64(o.beacon.bearing);
        }
        Ok(bound)
    }

    fn step_py(&mut self, py: Python<'_>, o: &Observation) -> PyResult<Twist> {
        let obs = self.observation(py, o)?;
        let obj = self.obj.bind(py).clone();
        let out = obj.call_method1(intern!(py, "step"), (obs,))?;
        let (v, omega): (f64, f64) = out.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "step() must return (v, omega), two numbers (m/s, rad/s); it returned {}",
                out.repr()
                    .map_or_else(|_| "?".to_string(), |r| r.to_string())
            ))
        })?;
        if !v.is_finite() || !omega.is_finite() {
            return Err(PyTypeError::new_err(format!(
                "step() returned a non-finite command ({v}, {omega})"
            )));
        }
        self.read_attributes(py, &obj)?;
        Ok(Twist::new(
            from_f64(v / TWIST_UNIT),
            from_f64(omega / TWIST_UNIT),
        ))
    }

    /// The optional attribute `name` of the controller: from the instance's `__dict__`
    /// if it has one, else from its class (looked up once) or a plain `getattr`; a
    /// missing attribute costs no exception.
    fn attribute<'py>(
        &self,
        obj: &Bound<'py, PyAny>,
        name: &Bound<'py, PyString>,
        k: usize,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let py = obj.py();
        if let Some(d) = &self.dict
            && let Some(v) = d.bind(py).get_item(name)?
        {
            return Ok(Some(v));
        }
        if self.dict.is_none() || self.on_class[k] {
            return obj.getattr_opt(name);
        }
        Ok(None)
    }

    /// The optional `state`, `events` and `unreachable` attributes, after a step.
    fn read_attributes(&mut self, py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<()> {
        if let Some(state) = self.attribute(obj, intern!(py, "state"), 0)? {
            let state = state
                .cast_into::<PyString>()
                .map_err(|_| PyTypeError::new_err("the controller's `state` must be a str"))?;
            let same = self
                .state
                .as_ref()
                .is_some_and(|(last, _)| last.as_ptr() == state.as_ptr());
            if !same {
                let label = intern_label(state.to_str()?);
                self.state = Some((state.unbind(), label));
            }
        }
        self.events = Events::NONE;
        if let Some(events) = self.attribute(obj, intern!(py, "events"), 1)?
            && !events.is_none()
        {
            if events.is_instance_of::<PyString>() {
                return Err(PyTypeError::new_err(
                    "`events` must be a collection of strs, e.g. (\"hit\",), not a str",
                ));
            }
            for e in events.try_iter()? {
                let e = e?;
                let name: &str = e.extract().map_err(|_| {
                    PyTypeError::new_err("`events` must hold strs: hit, leave, reversal")
                })?;
                match name {
                    "hit" => self.events.hit = true,
                    "leave" => self.events.leave = true,
                    "reversal" => self.events.reversal = true,
                    other => {
                        return Err(PyTypeError::new_err(format!(
                            "unknown event '{other}' in `events`: hit, leave or reversal"
                        )));
                    }
                }
            }
        }
        if let Some(u) = self.attribute(obj, intern!(py, "unreachable"), 2)? {
            self.unreachable = u.is_truthy()?;
        }
        Ok(())
    }
}

/// A Python thread state for a thread Python did not start (a sweep's worker), kept for
/// one controller's episode and released (not holding the interpreter) between its
/// calls. Without it every call from such a thread would create and destroy a thread
/// state: several microseconds a tick. It goes with the controller, on the thread that
/// made it, inside the sweep, while the interpreter is alive.
struct ThreadState {
    gil: pyo3::ffi::PyGILState_STATE,
    saved: *mut pyo3::ffi::PyThreadState,
}

// The controller, and with it the thread state, is made, stepped and dropped by one
// worker thread (the runner's and `bugnav.run`'s episodes never move between threads).
unsafe impl Send for ThreadState {}

impl ThreadState {
    /// A lasting thread state if this thread has none; `None` on Python's own threads.
    fn for_this_thread() -> Option<ThreadState> {
        unsafe {
            if !pyo3::ffi::PyGILState_GetThisThreadState().is_null() {
                return None;
            }
            let gil = pyo3::ffi::PyGILState_Ensure();
            let saved = pyo3::ffi::PyEval_SaveThread();
            Some(ThreadState { gil, saved })
        }
    }
}

impl Drop for ThreadState {
    fn drop(&mut self) {
        unsafe {
            pyo3::ffi::PyEval_RestoreThread(self.saved);
            pyo3::ffi::PyGILState_Release(self.gil);
        }
    }
}

impl Controller for PyController {
    fn step(&mut self, obs: &Observation) -> Twist {
        Python::attach(|py| match self.step_py(py, obs) {
            Ok(t) => t,
            Err(e) => fail(e, format!("{} at tick {}", self.name, obs.tick)),
        })
    }

    fn state_label(&self) -> &'static str {
        self.state.as_ref().map_or("python", |(_, l)| l)
    }

    fn events(&self) -> Events {
        self.events
    }

    fn unreachable(&self) -> bool {
        self.unreachable
    }
}

/// Makes a registered Python class's controllers.
#[derive(Debug)]
struct PyBuilder {
    name: &'static str,
}

impl ExternalBuilder for PyBuilder {
    fn build(&self, params: &ControllerParams) -> BoxedController {
        let thread = ThreadState::for_this_thread();
        Python::attach(|py| {
            let made = py
                .import(intern!(py, "bugnav._controllers"))
                .and_then(|m| m.call_method1(intern!(py, "instantiate"), (self.name, params.seed)));
            let made = made.and_then(|obj| {
                let dict = obj
                    .getattr_opt(intern!(py, "__dict__"))?
                    .and_then(|d| d.cast_into::<PyDict>().ok())
                    .map(Bound::unbind);
                let class = obj.get_type();
                let mut on_class = [false; 3];
                for (k, name) in ["state", "events", "unreachable"].into_iter().enumerate() {
                    on_class[k] = class.hasattr(name)?;
                }
                Ok((obj, dict, on_class))
            });
            match made {
                Ok((obj, dict, on_class)) => Box::new(PyController {
                    name: self.name,
                    obj: obj.unbind(),
                    dict,
                    on_class,
                    obs: None,
                    values: Vec::new(),
                    state: None,
                    events: Events::NONE,
                    unreachable: false,
                    _thread: thread,
                }) as BoxedController,
                Err(e) => fail(e, format!("{}: making the controller", self.name)),
            }
        })
    }
}

/// The registry's resolver for `py:` names: asks the package to describe the class
/// (importing it if need be), and keeps its entry for the life of the process (a new one
/// if the class's robot or summary changes).
pub fn resolve(name: &str) -> Option<Result<&'static AlgorithmInfo, String>> {
    if !name.starts_with(EXTERNAL_PREFIX) {
        return None;
    }
    static SEEN: Mutex<Option<HashMap<String, &'static AlgorithmInfo>>> = Mutex::new(None);
    let seen = || SEEN.lock().unwrap_or_else(|p| p.into_inner());
    // Described every time (a class redefined in a notebook may change its robot or its
    // docstring); an entry is made anew only when that changed. Not under the lock:
    // describing takes the interpreter, which another thread holding it may be waiting
    // on this lock for.
    let described = Python::attach(|py| -> PyResult<(String, String)> {
        py.import(intern!(py, "bugnav._controllers"))?
            .call_method1(intern!(py, "describe"), (name,))?
            .extract()
    });
    let (summary, robot) = match described {
        Ok(d) => d,
        Err(e) => return Some(Err(e.to_string())),
    };
    let robot = match robot.as_str() {
        "wedge" => Robot::WedgeOnly,
        "omni" => Robot::Omni,
        _ => Robot::Wedge,
    };
    let mut seen = seen();
    let seen = seen.get_or_insert_with(HashMap::new);
    if let Some(a) = seen.get(name)
        && a.summary == summary
        && a.robot == robot
    {
        return Some(Ok(a));
    }
    let name: &'static str = Box::leak(name.to_string().into_boxed_str());
    let info: &'static AlgorithmInfo = Box::leak(Box::new(AlgorithmInfo {
        name,
        summary: Box::leak(summary.into_boxed_str()),
        builder: Builder::External(Box::leak(Box::new(PyBuilder { name }))),
        senses: &NoiseInput::ALL,
        robot,
        category: "external (Python)",
        leave: "its own",
    }));
    seen.insert(name.to_string(), info);
    Some(Ok(info))
}

/// `Observation`'s type, for the module.
pub fn observation_type(py: Python<'_>) -> Bound<'_, pyo3::types::PyType> {
    PyObservation::type_object(py)
}
