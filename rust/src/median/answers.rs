//! Where a batch's answers go: a vector of [`Solution`]s, or the columns of their fields
//! (a caller's arrays, written in place by the threads that solve the sets).

use super::Solution;
use rayon::prelude::*;

/// Sets per task of [`SolutionColumns::of`].
const COLUMN_SETS: usize = 4096;

/// The fields of a batch's solutions, a vector each (the arrays a caller hands on).
pub struct SolutionColumns {
    pub fun: Vec<f64>,
    pub gap: Vec<f64>,
    pub nit: Vec<i64>,
    pub vertex: Vec<i64>,
    pub unique: Vec<bool>,
    pub status: Vec<u8>,
}

impl SolutionColumns {
    /// The columns of `sols`, in one pass on the current thread pool: the columns are
    /// allocated zeroed (untouched pages) and each task writes its part of all six.
    pub fn of(sols: &[Solution]) -> SolutionColumns {
        let mut c = SolutionColumns::zeroed(sols.len());
        let parts = sols
            .par_chunks(COLUMN_SETS)
            .zip(c.columns().pieces(COLUMN_SETS));
        parts.for_each(|(s, mut out)| {
            for (k, sol) in s.iter().enumerate() {
                out.put(k, sol);
            }
        });
        c
    }

    /// `n` answers' columns of zeros (untouched pages until written).
    pub fn zeroed(n: usize) -> SolutionColumns {
        SolutionColumns {
            fun: vec![0.0; n],
            gap: vec![0.0; n],
            nit: vec![0; n],
            vertex: vec![0; n],
            unique: vec![false; n],
            status: vec![0; n],
        }
    }

    /// The columns as slices to write.
    pub fn columns(&mut self) -> ColumnsMut<'_> {
        ColumnsMut {
            fun: &mut self.fun,
            gap: &mut self.gap,
            nit: &mut self.nit,
            vertex: &mut self.vertex,
            unique: &mut self.unique,
            status: &mut self.status,
        }
    }
}

/// A batch's answers as the columns of their fields, one slice each (all of one length):
/// `status` holds [`super::Status`] as its number.
pub struct ColumnsMut<'a> {
    pub fun: &'a mut [f64],
    pub gap: &'a mut [f64],
    pub nit: &'a mut [i64],
    pub vertex: &'a mut [i64],
    pub unique: &'a mut [bool],
    pub status: &'a mut [u8],
}

impl<'a> ColumnsMut<'a> {
    /// The number of answers, or None when the columns' lengths differ.
    pub fn common_len(&self) -> Option<usize> {
        let n = self.fun.len();
        let lens = [
            self.gap.len(),
            self.nit.len(),
            self.vertex.len(),
            self.unique.len(),
            self.status.len(),
        ];
        lens.iter().all(|&l| l == n).then_some(n)
    }

    /// An error naming the columns unless each holds `n` answers.
    pub(crate) fn check(&self, n: usize) -> crate::error::Result<()> {
        if self.common_len() == Some(n) {
            return Ok(());
        }
        Err(crate::error::Error::new(
            "columns",
            format!("expected {n} answers in each column"),
        ))
    }

    /// Answers `..k` and `k..`.
    fn split_at(self, k: usize) -> (ColumnsMut<'a>, ColumnsMut<'a>) {
        let (fun, fun2) = self.fun.split_at_mut(k);
        let (gap, gap2) = self.gap.split_at_mut(k);
        let (nit, nit2) = self.nit.split_at_mut(k);
        let (vertex, vertex2) = self.vertex.split_at_mut(k);
        let (unique, unique2) = self.unique.split_at_mut(k);
        let (status, status2) = self.status.split_at_mut(k);
        (
            ColumnsMut {
                fun,
                gap,
                nit,
                vertex,
                unique,
                status,
            },
            ColumnsMut {
                fun: fun2,
                gap: gap2,
                nit: nit2,
                vertex: vertex2,
                unique: unique2,
                status: status2,
            },
        )
    }

    /// Consecutive pieces of `size` answers (the last may be shorter).
    fn pieces(self, size: usize) -> Vec<ColumnsMut<'a>> {
        let mut out = Vec::with_capacity(self.fun.len().div_ceil(size));
        let mut rest = self;
        while rest.fun.len() > size {
            let (piece, tail) = rest.split_at(size);
            out.push(piece);
            rest = tail;
        }
        out.push(rest);
        out
    }

    /// Answer `i` is `sol`.
    #[inline]
    fn put(&mut self, i: usize, sol: &Solution) {
        self.fun[i] = sol.fun;
        self.gap[i] = sol.gap;
        self.nit[i] = i64::from(sol.nit);
        self.vertex[i] = sol.vertex;
        self.unique[i] = sol.unique;
        self.status[i] = sol.status as u8;
    }
}

/// Where a batch's answers go.
pub(crate) enum Answers<'a> {
    Solutions(&'a mut [Solution]),
    Columns(ColumnsMut<'a>),
}

/// The most answers a block hands [`Answers::with_block`]'s work at once.
pub(crate) const BLOCK_MAX: usize = 256;

impl<'a> Answers<'a> {
    pub(crate) fn len(&self) -> usize {
        match self {
            Answers::Solutions(s) => s.len(),
            Answers::Columns(c) => c.fun.len(),
        }
    }

    /// Answers `..k` and `k..`.
    pub(crate) fn split_at(self, k: usize) -> (Answers<'a>, Answers<'a>) {
        match self {
            Answers::Solutions(s) => {
                let (a, b) = s.split_at_mut(k);
                (Answers::Solutions(a), Answers::Solutions(b))
            }
            Answers::Columns(c) => {
                let (a, b) = c.split_at(k);
                (Answers::Columns(a), Answers::Columns(b))
            }
        }
    }

    /// Consecutive pieces of `size` answers (the last may be shorter; none when empty).
    pub(crate) fn pieces(self, size: usize) -> Vec<Answers<'a>> {
        let mut out = Vec::with_capacity(self.len().div_ceil(size));
        let mut rest = self;
        while rest.len() > size {
            let (piece, tail) = rest.split_at(size);
            out.push(piece);
            rest = tail;
        }
        if rest.len() > 0 {
            out.push(rest);
        }
        out
    }

    /// `work` on this block's solutions (at most [`BLOCK_MAX`]): the caller's own, or a
    /// buffer in the cache whose answers are then written to the columns.
    pub(crate) fn with_block<R>(self, work: impl FnOnce(&mut [Solution]) -> R) -> R {
        match self {
            Answers::Solutions(s) => work(s),
            Answers::Columns(mut c) => {
                let n = c.fun.len();
                assert!(n <= BLOCK_MAX);
                let mut buf = [Solution::UNSET; BLOCK_MAX];
                let out = work(&mut buf[..n]);
                for (i, sol) in buf[..n].iter().enumerate() {
                    c.put(i, sol);
                }
                out
            }
        }
    }
}
