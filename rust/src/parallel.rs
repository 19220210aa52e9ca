//! Threads and long-running work: the pools behind `workers=` (built once per thread count)
//! and the callback that long loops call between chunks (progress, Ctrl-C).

use crate::error::{Error, Result};
use rayon::{ThreadPool, ThreadPoolBuilder};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Called after each chunk of long work with `(done, total)`; returning false stops the work,
/// which then fails with [`interrupted`].
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64) -> bool;

/// A progress callback that never stops the work.
pub fn no_progress(_done: u64, _total: u64) -> bool {
    true
}

/// The error of work stopped by its progress callback.
pub fn interrupted() -> Error {
    Error::new("progress", "the work was stopped between chunks")
}

/// Whether `workers` asks for more than the calling thread (None: every core).
pub fn is_parallel(workers: Option<usize>) -> bool {
    workers != Some(1)
}

/// Run `f` with `workers` threads: None = rayon's global pool, Some(1) = the calling thread
/// (callers then run their loops serially), Some(n) = a pool of n threads, built on first use
/// and kept for later calls.
pub fn install<T: Send>(workers: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match workers {
        None | Some(1) => Ok(f()),
        Some(0) => Err(Error::new("workers", "must be a positive thread count")),
        Some(n) => Ok(pool(n)?.install(f)),
    }
}

fn pool(n: usize) -> Result<Arc<ThreadPool>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<ThreadPool>>>> = OnceLock::new();
    let mut pools = POOLS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(p) = pools.get(&n) {
        return Ok(p.clone());
    }
    let p = ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map(Arc::new)
        .map_err(|e| Error::new("workers", format!("cannot start {n} threads: {e}")))?;
    pools.insert(n, p.clone());
    Ok(p)
}
