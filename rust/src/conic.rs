//! Formation-level standby points as a second-order cone program (docs/model.md, "The
//! formation's standby points"), solved by Clarabel's interior-point method with a
//! duality-gap certificate.
//!
//! `min_X sum_b q_b max_i tau_i(P_ib - x_i)` is convex at constant speed, and
//! `tau(d) <= t` is the cone `k t - V_l d_x >= |(V_max d_x, sqrt(k) d_lat)|`, `k = V_max^2 -
//! V_l^2`. With an epigraph variable `t_b` per formation the problem is
//!
//! ```text
//! min  sum_b q_b t_b   over x (N x D) and t (M)
//! s.t. (k t_b - V_l d_x, V_max d_x, sqrt(k) d_lat) in SOC(D + 1),  d = P_ib - x_i,  all i, b
//! ```
//!
//! one cone per (UAV, formation) pair. It is solved in units where the slots' spread is 1
//! and the top speed is 1 (coordinates centred on the slots' bounding box and divided by its
//! half-width; times multiplied by `V_max / L`), so that the solver's tolerances mean the
//! same at any scale.

use crate::error::{fail, Result};
use crate::motion::Speeds;
use crate::standby::formation_time;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Relative and absolute duality-gap tolerance asked of the solver (in scaled units, where
/// the objective is of order 1).
pub const GAP_TOL: f64 = 1e-9;

/// The conic program of one formation-level standby problem, in Clarabel's form
/// `min q'z  s.t.  b - A z in K` (no quadratic term), in scaled units.
pub struct Program {
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    pub q: Vec<f64>,
    /// Cones: `N * M` second-order cones of dimension `D + 1`.
    pub cones: usize,
    pub cone_dim: usize,
    /// Coordinates `(p - centre) / length`; times `t V_max / length`.
    pub centre: Vec<f64>,
    pub length: f64,
    pub uavs: usize,
    pub formations: usize,
    pub dim: usize,
    /// `V_l / V_max`.
    pub speed_ratio: f64,
    /// Every slot is the same point (no spread): the optimum is that point for every UAV.
    pub coincident: bool,
}

/// The certified optimum (or what the solver reached, with its status).
#[derive(Clone, Debug)]
pub struct ConicSolution {
    /// Standby points `(N, D)`, in the caller's coordinates.
    pub x: Vec<f64>,
    /// `sum_b q_b max_i tau_i(P_ib - x_i)` at `x`, seconds (exact evaluation).
    pub time: f64,
    /// `time - dual`, seconds: how far `time` can be above the optimum.
    pub gap: f64,
    /// The solver's primal objective, seconds.
    pub primal: f64,
    /// A lower bound of the optimum from the solver's duals, valid whatever their residual
    /// (see `dual_bound`), seconds.
    pub dual: f64,
    /// The solver's status in words ("solved", "almost solved", "max iterations", ...).
    pub status: &'static str,
    pub solved: bool,
    pub iterations: u32,
    /// The solver's variables in scaled units: `z = (x, t)`, the cone duals `y` and slacks
    /// `s`, for an independent check of the certificate.
    pub z: Vec<f64>,
    pub y: Vec<f64>,
    pub s: Vec<f64>,
}

fn status_text(s: SolverStatus) -> (&'static str, bool) {
    match s {
        SolverStatus::Solved => ("solved", true),
        SolverStatus::AlmostSolved => ("almost solved (reduced accuracy)", true),
        SolverStatus::MaxIterations => ("iteration limit", false),
        SolverStatus::MaxTime => ("time limit", false),
        SolverStatus::NumericalError => ("numerical error", false),
        SolverStatus::InsufficientProgress => ("insufficient progress", false),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            ("primal infeasible", false)
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            ("dual infeasible", false)
        }
        _ => ("not solved", false),
    }
}

/// The program of `slots` `(N, M, D)` with formation probabilities `q` (M,, summing to 1).
pub fn program(
    slots: &[f64],
    q: &[f64],
    n: usize,
    m: usize,
    d: usize,
    speeds: &Speeds,
) -> Result<Program> {
    if n == 0 || m == 0 || d == 0 || slots.len() != n * m * d || q.len() != m {
        return fail(
            "slots",
            "expected shape (N, M, D) with N, M, D >= 1 and M weights",
        );
    }
    let centre: Vec<f64> = (0..d)
        .map(|a| {
            let column = slots.chunks(d).map(|p| p[a]);
            let lo = column.clone().fold(f64::INFINITY, f64::min);
            let hi = column.fold(f64::NEG_INFINITY, f64::max);
            lo / 2.0 + hi / 2.0
        })
        .collect();
    let spread = slots
        .chunks(d)
        .flat_map(|p| p.iter().zip(&centre).map(|(v, c)| (v - c).abs()))
        .fold(0.0f64, f64::max);
    let length = if spread > 0.0 { spread } else { 1.0 };
    let r = speeds.leader() / speeds.max();
    let k = (1.0 - r) * (1.0 + r);
    let sk = k.sqrt();
    let rows = n * m * (d + 1);
    let mut b = vec![0.0; rows];
    for i in 0..n {
        for f in 0..m {
            let row = (i * m + f) * (d + 1);
            let p = &slots[(i * m + f) * d..(i * m + f + 1) * d];
            let px = (p[0] - centre[0]) / length;
            b[row] = -r * px;
            b[row + 1] = px;
            for a in 1..d {
                b[row + 1 + a] = sk * (p[a] - centre[a]) / length;
            }
        }
    }
    // Columns: x_ia (N * D), then t_f (M).
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for i in 0..n {
        for a in 0..d {
            for f in 0..m {
                let row = (i * m + f) * (d + 1);
                if a == 0 {
                    rowval.extend([row, row + 1]);
                    nzval.extend([-r, 1.0]);
                } else {
                    rowval.push(row + 1 + a);
                    nzval.push(sk);
                }
            }
            colptr.push(rowval.len());
        }
    }
    for f in 0..m {
        for i in 0..n {
            rowval.push((i * m + f) * (d + 1));
            nzval.push(-k);
        }
        colptr.push(rowval.len());
    }
    let cols = n * d + m;
    let a = CscMatrix::new(rows, cols, colptr, rowval, nzval);
    let mut cost = vec![0.0; cols];
    cost[n * d..].copy_from_slice(q);
    Ok(Program {
        a,
        b,
        q: cost,
        cones: n * m,
        cone_dim: d + 1,
        centre,
        length,
        uavs: n,
        formations: m,
        dim: d,
        speed_ratio: r,
        coincident: spread == 0.0,
    })
}

/// `(t, u)` projected onto the second-order cone `{t >= |u|}`.
fn project_soc(v: &mut [f64]) {
    let norm = v[1..].iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm <= v[0] {
        return;
    }
    if norm <= -v[0] {
        v.iter_mut().for_each(|x| *x = 0.0);
        return;
    }
    let scale = (v[0] + norm) / 2.0;
    v[0] = scale;
    v[1..].iter_mut().for_each(|x| *x *= scale / norm);
}

/// A lower bound of the optimum from the solver's duals `y`, valid whatever their residual
/// (scaled units; `best` is the objective at a feasible point, here the returned one).
///
/// With `y` projected into the (self-dual) cones, `y's >= 0` for every feasible slack
/// `s = b - A z`, so every feasible `z` has `q'z >= q'z - y'(b - A z) = r'z - b'y` with
/// `r = A'y + q`. At the optimum `z*`: `t*_f >= 0` (times) and `q't* <= best`, so
/// `t*_f <= best / q_f`; and `tau >= |d| / (1 + V_l / V_max)` in these units, so each
/// `|P_if - x*_i| <= (1 + r) t*_f`. Hence `|z*|_inf <= Z` below, and the optimum is at least
/// `-b'y - |r|_1 Z`. Rounding of these sums is covered by a relative margin.
fn dual_bound(p: &Program, y: &[f64], best: f64) -> f64 {
    let mut y = y.to_vec();
    y.chunks_mut(p.cone_dim).for_each(project_soc);
    let mut r = p.q.clone();
    for (col, out) in r.iter_mut().enumerate() {
        for k in p.a.colptr[col]..p.a.colptr[col + 1] {
            *out += p.a.nzval[k] * y[p.a.rowval[k]];
        }
    }
    let residual: f64 = r.iter().map(|v| v.abs()).sum();
    let by: f64 = p.b.iter().zip(&y).map(|(b, y)| b * y).sum();
    // Formations with weight: t*_f <= best / q_f, and any one of them bounds every x*_i.
    let r_speed = p.speed_ratio;
    let weighted = (0..p.formations)
        .map(|f| p.q[p.uavs * p.dim + f])
        .filter(|&w| w > 0.0);
    let t_weighted = weighted.clone().map(|w| best / w).fold(0.0f64, f64::max);
    let t_closest = weighted.map(|w| best / w).fold(f64::INFINITY, f64::min);
    let x_top = 1.0 + (1.0 + r_speed) * t_closest;
    // Formations without weight: at an optimum their t_f can be the slowest of their times,
    // at most |d| / (1 - r) with |d|_2 <= sqrt(D) (1 + x_top).
    let t_free = (p.dim as f64).sqrt() * (1.0 + x_top) / (1.0 - r_speed);
    let has_free = (0..p.formations).any(|f| p.q[p.uavs * p.dim + f] == 0.0);
    let z_top = x_top
        .max(t_weighted)
        .max(if has_free { t_free } else { 0.0 });
    let bound = -by - residual * z_top;
    bound - 1e-12 * (by.abs() + residual * z_top + best.abs())
}

/// The formation-level standby points by the conic program; the statuses other than solved
/// are reported in the result, not raised.
pub fn formation_standby_conic(
    slots: &[f64],
    q: &[f64],
    n: usize,
    m: usize,
    d: usize,
    speeds: &Speeds,
) -> Result<ConicSolution> {
    let p = program(slots, q, n, m, d, speeds)?;
    let cols = n * d + m;
    if p.coincident {
        // Every slot is one point: each UAV waits there, at no time. The program has no
        // scale to solve in (a unit length would be arbitrary, and far off at tiny slots).
        let x: Vec<f64> = (0..n).flat_map(|_| p.centre.iter().copied()).collect();
        return Ok(ConicSolution {
            time: formation_time(slots, q, &x, n, m, d, speeds),
            x,
            gap: 0.0,
            primal: 0.0,
            dual: 0.0,
            status: "solved",
            solved: true,
            iterations: 0,
            z: vec![0.0; cols],
            y: vec![0.0; p.b.len()],
            s: p.b.clone(),
        });
    }
    let zero = CscMatrix::zeros((cols, cols));
    let cones: Vec<SupportedConeT<f64>> = (0..p.cones)
        .map(|_| SupportedConeT::SecondOrderConeT(p.cone_dim))
        .collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(GAP_TOL)
        .tol_gap_rel(GAP_TOL)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| crate::error::Error::new("settings", format!("{e:?}")))?;
    let mut solver =
        DefaultSolver::new(&zero, &p.q, &p.a, &p.b, &cones, settings).map_err(|e| {
            crate::error::Error::new(
                "slots",
                format!("the conic solver refused the problem ({e:?})"),
            )
        })?;
    solver.solve();
    let sol = &solver.solution;
    let (status, solved) = status_text(sol.status);
    let seconds = p.length / speeds.max();
    let x: Vec<f64> = (0..n * d)
        .map(|j| sol.x[j] * p.length + p.centre[j % d])
        .collect();
    let time = formation_time(slots, q, &x, n, m, d, speeds);
    let dual = dual_bound(&p, &sol.z, time / seconds) * seconds;
    Ok(ConicSolution {
        x,
        time,
        gap: (time - dual).max(0.0),
        primal: sol.obj_val * seconds,
        dual,
        status,
        solved,
        iterations: sol.iterations,
        z: sol.x.clone(),
        y: sol.z.clone(),
        s: sol.s.clone(),
    })
}
