//! The Python bindings (`sdfast._core`): the only files that know pyo3. Each topic's file
//! converts arrays and options and calls one core function with the GIL released; this file
//! registers them all and maps core errors to Python exceptions in one place.

mod assign;
mod avoid;
mod collision;
mod density;
mod energy;
mod flight;
mod kinematics;
mod median;
mod motion;
mod scenario;
mod standby;
mod turn;

use crate::error::Error;
use crate::parallel::{Run, Stop};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::time::Duration;

create_exception!(
    sdfast._core,
    SdfastError,
    PyValueError,
    "A value that sdfast cannot work with; the message names the argument."
);

create_exception!(
    sdfast._core,
    InternalError,
    PyRuntimeError,
    "A bug in sdfast (a panic of its core), named by the function it happened in."
);

/// A binding's body, with a panic (a bug: no input should cause one) raised as an
/// `InternalError` naming the function instead of unwinding into Python.
pub(crate) fn guarded<T>(name: &str, body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(InternalError::new_err(format!(
            "{name}: internal error in sdfast's core ({what}); please report it with the input"
        )))
    })
}

/// The one mapping from the core's error to Python.
pub(crate) fn to_py(e: Error) -> PyErr {
    SdfastError::new_err(e.to_string())
}

/// Run `work` with the GIL released on `workers` threads. After each of its chunks, the
/// `Run`'s progress callback takes the GIL back to check for Ctrl-C and to call the Python
/// `progress(done, total)`, if any; an exception there stops the work and is raised.
pub(crate) fn detached<T: Send>(
    py: Python<'_>,
    workers: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(Run) -> crate::error::Result<T> + Send,
) -> PyResult<T> {
    let callback: Option<Py<PyAny>> = progress.map(|p| p.clone().unbind());
    let mut failure: Option<PyErr> = None;
    let out = py.detach(|| {
        let mut between = |done: u64, total: u64| {
            Python::attach(|py| {
                let res = py.check_signals().and_then(|()| match &callback {
                    Some(cb) => cb.call1(py, (done, total)).map(drop),
                    None => Ok(()),
                });
                res.map_err(|e| failure = Some(e)).is_ok()
            })
        };
        work(Run::with_progress(workers, &mut between))
    });
    match failure {
        Some(e) => Err(e),
        None => out.map_err(to_py),
    }
}

/// Work of about this many steps or more runs watched (see [`watched`]); below it, a thread
/// would cost more than the work.
pub(crate) const WATCHED_STEPS: f64 = (1u64 << 20) as f64;

/// Run `work` with the GIL released, watched for Ctrl-C: for work that cannot pause between
/// chunks (one long flight), it runs on a thread of its own while this one takes the GIL
/// every 50 ms to check for signals, and on an exception requests `work`'s [`Stop`], waits
/// for it to end and raises. `steps` estimates the work; small work runs directly, unwatched.
pub(crate) fn watched<T: Send>(
    py: Python<'_>,
    steps: f64,
    work: impl FnOnce(&Stop) -> crate::error::Result<T> + Send,
) -> PyResult<T> {
    if steps < WATCHED_STEPS {
        return py.detach(|| work(Stop::never())).map_err(to_py);
    }
    let stop = Stop::default();
    let mut failure: Option<PyErr> = None;
    let joined = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = channel::<()>();
            let stop = &stop;
            let worker = scope.spawn(move || {
                let _done = done; // dropped when the work ends, even by a panic
                work(stop)
            });
            while let Err(RecvTimeoutError::Timeout) =
                finished.recv_timeout(Duration::from_millis(50))
            {
                if failure.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        failure = Some(e);
                        stop.request();
                    }
                }
            }
            worker.join()
        })
    });
    // A panic in the work goes on to `guarded`, as if it had happened on this thread.
    let out = joined.unwrap_or_else(|payload| std::panic::resume_unwind(payload));
    match failure {
        Some(e) => Err(e),
        None => out.map_err(to_py),
    }
}

#[pymodule]
mod _core {
    #[pymodule_export]
    use super::assign::{assign_batch, assign_cost_batch, assign_one};
    #[pymodule_export]
    use super::avoid::{deconflict_batch, safe_path_points};
    #[pymodule_export]
    use super::collision::{min_separation, straight_separation};
    #[pymodule_export]
    use super::density::{
        density_aircraft_savings, density_cubature, density_family, density_formation,
        density_savings, density_standby,
    };
    #[pymodule_export]
    use super::energy::{min_power_speed, optimal_return_speed, power_required};
    #[pymodule_export]
    use super::flight::{
        aircraft_standby_batch, plan_points_batch, plan_switch_batch, track_plan_batch, PlanTimes,
    };
    #[pymodule_export]
    use super::kinematics::{integrate_batch, integrate_kept_batch, simulate_switch_batch};
    #[pymodule_export]
    use super::median::{geometric_median_batch, geometric_median_single, status_fields};
    #[pymodule_export]
    use super::motion::{move_time, relative_speed};
    #[pymodule_export]
    use super::scenario::{
        check_transition, markov_monte_carlo, merge_pieces, plan_pieces, run_piece,
        scenario_mean_tp, scenario_rows, scenario_stats,
    };
    #[pymodule_export]
    use super::standby::{
        expected_time_batch, standby_formation, standby_formation_conic, standby_time_batch,
    };
    #[pymodule_export]
    use super::turn::{turn_path_points, turn_standby_batch, turn_time_batch};
    #[pymodule_export]
    use super::{InternalError, SdfastError};
    use crate::median::Status;
    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        // A panic is reported once, as an InternalError (see `guarded`), not also on stderr.
        std::panic::set_hook(Box::new(|_| {}));
        let messages: Vec<&str> = Status::ALL.iter().map(|s| s.message()).collect();
        let success: Vec<bool> = Status::ALL.iter().map(|s| s.success()).collect();
        m.add("STATUS_MESSAGES", messages)?;
        m.add("STATUS_SUCCESS", success)?;
        m.add("PIECE_SCENARIOS", crate::scenario::PIECE_SCENARIOS)?;
        m.add("PLAN_WORDS", crate::flight::WORD_NAMES.to_vec())?;
        m.add("MAX_PIECES", crate::flight::MAX_PIECES)?;
        m.add("PLAN_MAP_SCREEN_REACH", crate::flight::map::SCREEN_REACH)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
