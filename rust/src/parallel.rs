//! Threads and long-running work: the pools behind `workers=` (built once per thread count)
//! and the callback that long loops call between chunks (progress, Ctrl-C).

use crate::error::{Error, Result};
use rayon::{ThreadPool, ThreadPoolBuilder};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// Called after each chunk of long work with `(done, total)`; returning false stops the work,
/// which then fails with [`interrupted`].
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64) -> bool;

/// The error of work stopped by its progress callback.
pub fn interrupted() -> Error {
    Error::new("progress", "the work was stopped between chunks")
}

/// A request to stop, shared between whoever watches for Ctrl-C and work that cannot pause
/// between chunks (one long flight): such work polls [`Stop::requested`] every few thousand
/// steps and then fails with [`interrupted`].
#[derive(Debug, Default)]
pub struct Stop(AtomicBool);

impl Stop {
    /// A stop that nobody requests, for callers that do not watch.
    pub fn never() -> &'static Stop {
        static NEVER: Stop = Stop(AtomicBool::new(false));
        &NEVER
    }

    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Steps between two polls of a [`Stop`] (a power of two, for a mask).
pub const POLL_STEPS: usize = 1 << 14;

/// Whether `workers` asks for more than the calling thread (None: every core).
fn is_parallel(workers: Option<usize>) -> bool {
    workers != Some(1)
}

/// Run `f` with `workers` threads: None = rayon's global pool, Some(1) = the calling thread
/// (callers then run their loops serially), Some(n) = a pool of n threads, built on first use
/// and kept for later calls.
fn install<T: Send>(workers: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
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

/// How to run long work: the threads (see [`install`]) and an optional progress callback,
/// called after each chunk.
pub struct Run<'a> {
    pub workers: Option<usize>,
    pub progress: Option<Progress<'a>>,
}

impl<'a> Run<'a> {
    /// `workers` threads, no progress callback.
    pub fn threads(workers: Option<usize>) -> Self {
        Run {
            workers,
            progress: None,
        }
    }

    /// `workers` threads, with `progress` after each chunk.
    pub fn with_progress(workers: Option<usize>, progress: Progress<'a>) -> Self {
        Run {
            workers,
            progress: Some(progress),
        }
    }

    /// Whether the work spreads over more than the calling thread.
    pub fn is_parallel(&self) -> bool {
        is_parallel(self.workers)
    }

    /// [`install`] with these workers.
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T> {
        install(self.workers, f)
    }

    /// `f` of every index in `range`, in order, on these workers (in parallel unless only the
    /// calling thread was asked for).
    pub fn map_indices<T: Send>(
        &self,
        range: std::ops::Range<usize>,
        f: impl Fn(usize) -> T + Sync + Send,
    ) -> Result<Vec<T>> {
        use rayon::prelude::*;
        let parallel = self.is_parallel();
        self.install(|| {
            if parallel {
                range.into_par_iter().map(f).collect()
            } else {
                range.map(f).collect()
            }
        })
    }

    /// Report `(done, total)`; an error when the callback stops the work.
    pub fn report(&mut self, done: u64, total: u64) -> Result<()> {
        match &mut self.progress {
            Some(p) => {
                if p(done, total) {
                    Ok(())
                } else {
                    Err(interrupted())
                }
            }
            None => Ok(()),
        }
    }
}
