//! Python bindings of gaitopt: the extension module `gaitopt._gaitopt`. The pure-Python package
//! `gaitopt` (`python/gaitopt/`) wraps it: it turns a dict into run-file text, and the JSON these
//! functions return into dicts with numpy arrays. Every call runs with the GIL released on a
//! thread of its own, and Ctrl-C in Python stops it (`interruptible`).

use gait_experiments::error::GaitError;
use gait_experiments::results::Summary;
use gait_experiments::runfile::{self, Loaded};
use gait_experiments::sweep::SweepOptions;
use gait_experiments::{calibrate, fit, observed, optimize, shoot, sweep};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

/// How often a running call looks for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);

/// The run file: a path, or (`is_text`) the JSON text of a dict, named `<dict>` in errors.
fn load(run: &str, is_text: bool) -> Result<Loaded, GaitError> {
    if is_text {
        runfile::parse("<dict>", run)
    } else {
        runfile::load(run)
    }
}

/// The one model of the run file a single-model call solves: the base, or the variant
/// `variant`, with the `FIELD=VALUE` assignments `overrides` applied to it (as `--variant` and
/// `--set` on the CLI).
fn load_single(run: &str, is_text: bool, variant: Option<&str>, overrides: &[String]) -> Result<Loaded, GaitError> {
    load(run, is_text)?.single(variant, overrides)
}

/// A bad run file (a named field) raises `ValueError`, an interruption `KeyboardInterrupt`,
/// anything else `RuntimeError`; the message is the CLI's.
fn to_py_err(e: GaitError) -> PyErr {
    match e {
        GaitError::RunFile { .. } | GaitError::Field { .. } => PyValueError::new_err(e.to_string()),
        GaitError::Interrupted => PyKeyboardInterrupt::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// `value` as JSON text with sorted keys (the form of the CLI's files).
fn json<T: serde::Serialize>(value: &T) -> Result<String, GaitError> {
    serde_json::to_string(&gait_experiments::output::sorted(value)?)
        .map_err(|e| GaitError::field("output", e.to_string()))
}

/// Runs `work` on a thread of its own with the GIL released, looking for Ctrl-C every
/// [`POLL`]. On one it sets `cancel` (which a sweep checks before each point), waits for the work
/// to stop, so that nothing is left half-written, and raises `KeyboardInterrupt`.
fn interruptible<F>(py: Python<'_>, cancel: Arc<AtomicBool>, work: F) -> PyResult<String>
where
    F: FnOnce() -> Result<String, GaitError> + Send + 'static,
{
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    let mut rx = rx;
    loop {
        let (got, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
        rx = back;
        match got {
            Ok(result) => {
                let _ = worker.join();
                return result.map_err(to_py_err);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(signal) = py.check_signals() {
                    cancel.store(true, Ordering::SeqCst);
                    py.detach(move || {
                        let _ = rx.recv();
                        let _ = worker.join();
                    });
                    return Err(signal);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let _ = worker.join();
                return Err(PyRuntimeError::new_err(
                    "the computation panicked (a bug: please report it)",
                ));
            }
        }
    }
}

/// Solves the run file's swing (`gait shoot --json`), of its variant `variant`, with the
/// `FIELD=VALUE` assignments `overrides`: JSON text.
#[pyfunction]
#[pyo3(signature = (run, is_text, variant=None, overrides=Vec::new()))]
fn shoot_json(
    py: Python<'_>,
    run: String,
    is_text: bool,
    variant: Option<String>,
    overrides: Vec<String>,
) -> PyResult<String> {
    interruptible(py, Arc::new(AtomicBool::new(false)), move || {
        json(&shoot::run(&load_single(
            &run,
            is_text,
            variant.as_deref(),
            &overrides,
        )?)?)
    })
}

/// The optimal gait at `speed` m/s, or the run file's `speed_m_s` (`gait optimize --json`), of
/// its variant `variant`, with the `FIELD=VALUE` assignments `overrides`: JSON text.
#[pyfunction]
#[pyo3(signature = (run, is_text, speed=None, variant=None, overrides=Vec::new()))]
fn optimize_json(
    py: Python<'_>,
    run: String,
    is_text: bool,
    speed: Option<f64>,
    variant: Option<String>,
    overrides: Vec<String>,
) -> PyResult<String> {
    interruptible(py, Arc::new(AtomicBool::new(false)), move || {
        json(&optimize::run(
            &load_single(&run, is_text, variant.as_deref(), &overrides)?,
            speed,
        )?)
    })
}

/// Runs `work` on the folder `out`, or on a fresh temporary folder (removed afterwards, whatever
/// `work` returns) if `out` is `None`.
fn in_folder<T>(out: Option<String>, work: impl FnOnce(&Path) -> Result<T, GaitError>) -> Result<T, GaitError> {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    match out {
        Some(dir) => work(Path::new(&dir)),
        None => {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let dir = std::env::temp_dir().join(format!("gaitopt-python-{}-{n}", std::process::id()));
            let result = work(&dir);
            let _ = std::fs::remove_dir_all(&dir);
            result
        }
    }
}

/// Sweeps the run file into `out` (a temporary folder, removed afterwards, if `None`) on
/// `threads` threads (rayon's default if `None`): the summary as JSON text.
#[pyfunction]
#[pyo3(signature = (run, is_text, out=None, threads=None))]
fn sweep_json(
    py: Python<'_>,
    run: String,
    is_text: bool,
    out: Option<String>,
    threads: Option<usize>,
) -> PyResult<String> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads: must be at least 1"));
    }
    let cancel = Arc::new(AtomicBool::new(false));
    let options = SweepOptions {
        cancel: Some(cancel.clone()),
        ..Default::default()
    };
    interruptible(py, cancel, move || {
        let loaded = load(&run, is_text)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| GaitError::field("threads", e.to_string()))?;
        json(&in_folder(out, |dir| {
            pool.install(|| sweep::run(&loaded, dir, &options))
        })?)
    })
}

/// Fits the swing's muscle and friction parameters to a measured swing (`gait fit`): the
/// report as JSON text; `fit.json` and `fit.svg` are written into `out` (a temporary folder,
/// removed afterwards, if `None`). `swing` overrides the fit block's measured-swing CSV.
#[pyfunction]
#[pyo3(signature = (run, is_text, swing=None, out=None))]
fn fit_json(
    py: Python<'_>,
    run: String,
    is_text: bool,
    swing: Option<String>,
    out: Option<String>,
) -> PyResult<String> {
    interruptible(py, Arc::new(AtomicBool::new(false)), move || {
        let loaded = load(&run, is_text)?;
        json(&in_folder(out, |dir| fit::run(&loaded, swing.as_deref(), dir))?)
    })
}

/// Calibrates the cost coefficient the run's `calibrate` block names (`gait calibrate`): the
/// calibration as JSON text; its files are written into `out` (a temporary folder, removed
/// afterwards, if `None`).
#[pyfunction]
#[pyo3(signature = (run, is_text, out=None))]
fn calibrate_json(py: Python<'_>, run: String, is_text: bool, out: Option<String>) -> PyResult<String> {
    interruptible(py, Arc::new(AtomicBool::new(false)), move || {
        let loaded = load(&run, is_text)?;
        json(&in_folder(out, |dir| calibrate::run(&loaded, dir))?)
    })
}

/// Writes the stride of an optimisation's report (`report`, its JSON text) to `path` as an
/// OpenSim Storage file and beside it as CSV over % of the gait cycle (`gait optimize --mot`).
#[pyfunction]
fn to_mot_json(report: String, path: String) -> PyResult<()> {
    let value: serde_json::Value =
        serde_json::from_str(&report).map_err(|e| PyValueError::new_err(format!("result: {e}")))?;
    optimize::export(&value, Path::new(&path)).map_err(to_py_err)
}

/// A sweep's `points.csv` (one column per grid field after `variant`) from its summary's JSON.
#[pyfunction]
fn points_csv(summary: String) -> PyResult<String> {
    let s: Summary = serde_json::from_str(&summary)
        .map_err(|e| PyValueError::new_err(format!("summary: not a sweep's summary: {e}")))?;
    Ok(s.csv())
}

/// The shipped observed data sets: JSON text, a list of `{name, citation, observations}`.
#[pyfunction]
fn data_sets_json() -> PyResult<String> {
    json(&observed::data_sets()).map_err(to_py_err)
}

/// The extension module.
#[pymodule]
fn _gaitopt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(shoot_json, m)?)?;
    m.add_function(wrap_pyfunction!(optimize_json, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_json, m)?)?;
    m.add_function(wrap_pyfunction!(fit_json, m)?)?;
    m.add_function(wrap_pyfunction!(data_sets_json, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate_json, m)?)?;
    m.add_function(wrap_pyfunction!(to_mot_json, m)?)?;
    m.add_function(wrap_pyfunction!(points_csv, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
