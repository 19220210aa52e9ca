//! The Python bindings (`sdfast._core`): the only files that know pyo3. Each topic's file
//! converts arrays and options and calls one core function with the GIL released; this file
//! registers them and maps core errors to Python exceptions in one place.

mod collision;
mod energy;
mod kinematics;
mod median;
mod motion;
mod scenario;
mod standby;

use crate::error::Error;
use crate::parallel::Progress;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    _core,
    SdfastError,
    PyValueError,
    "A value that sdfast cannot work with; the message names the argument."
);

/// The one mapping from the core's error to Python.
pub(crate) fn to_py(e: Error) -> PyErr {
    SdfastError::new_err(e.to_string())
}

/// Run `work` with the GIL released. Between its chunks, `work`'s progress callback takes the
/// GIL back to check for Ctrl-C and to call the Python `progress(done, total)`, if any; an
/// exception there stops the work and is raised.
pub(crate) fn detached<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(Progress) -> crate::error::Result<T> + Send,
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
        work(&mut between)
    });
    match failure {
        Some(e) => Err(e),
        None => out.map_err(to_py),
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SdfastError", m.py().get_type::<SdfastError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    collision::register(m)?;
    energy::register(m)?;
    kinematics::register(m)?;
    median::register(m)?;
    motion::register(m)?;
    scenario::register(m)?;
    standby::register(m)?;
    Ok(())
}
