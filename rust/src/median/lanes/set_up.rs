//! Setting sets up in lanes: each group of sets loaded centred and normalized, its scale,
//! the collinearity test, the screening and the vertex test at the best data point.

use super::{gap_from, prefetch, Block, Frame, Group, Loaded, MAX_POINTS};
use crate::median::simd::{dot, each, each_of, norm, select, sub, Mask, LANES, P, V};
use crate::median::{
    wide_weights, Solution, Status, Weights, COINCIDENT_RTOL, FLAT_RTOL, GAP_FLOOR,
};

/// The lanes where [`crate::motion::safe_scale`] of a size `v >= 0` (not NaN) is 1: `v` in
/// 1e-150..=1e150, zero, or not finite.
#[inline(always)]
fn unit_scale(v: V) -> Mask {
    let zero = V::splat(0.0);
    let in_range = V::splat(1e-150).le(v).and(v.le(V::splat(1e150)));
    in_range.either(v.le(zero)).either(v.finite().not())
}

/// Sets `sets` of the block up in lanes: load (centred, normalized), the scale, the
/// collinearity test, the screening and the vertex test at the best data point. Each answers
/// at its vertex, goes to the one-set path, or waits in `group` for a lane.
#[inline(always)]
pub(super) fn set_up<const D: usize>(
    block: &mut Block<D>,
    sets: std::ops::Range<usize>,
    group: &mut Group<D>,
) {
    let (m, opts, lin) = (block.m, block.opts, block.lin);
    let real = sets.len();
    let zero = V::splat(0.0);
    let Loaded { pts, q, .. } = &mut group.sets;
    // Spare lanes repeat the group's first set.
    let sets_of: [usize; LANES] = each(|l| sets.start + if l < real { l } else { 0 });
    // Each set's points and weights, sliced to their lengths (so that indices below them need
    // no checks); equal weights are ones.
    let (all, _) = block.points.as_chunks::<D>();
    let p: [&[[f64; D]]; LANES] = each(|l| &all[sets_of[l] * m..][..m]);
    let w: Option<[&[f64]; LANES]> = match block.weights {
        Weights::Equal => None,
        Weights::Shared(w) => Some(each(|_| &w[..m])),
        Weights::PerSet(w) => Some(each(|l| &w[sets_of[l] * m..][..m])),
    };
    // The next group's numbers are fetched while this one is set up.
    let ahead = sets.end..(sets.end + LANES);
    let end = (block.x.len() / D).min(ahead.end);
    if ahead.start < end {
        prefetch(&block.points[ahead.start * m * D..end * m * D]);
        if let Weights::PerSet(w) = block.weights {
            prefetch(&w[ahead.start * m..end * m]);
        }
    }
    // Lane vectors built from each set's numbers, in registers (a lane-by-lane store read
    // back whole would wait for the stores); `bad` where a weight is not finite and > 0 or a
    // coordinate is not finite.
    let (mut bad, mut largest) = (Mask::from_bits(0), zero);
    for (j, qj) in q[..m].iter_mut().enumerate() {
        *qj = w.map_or(V::splat(1.0), |w| V::new(each(|l| w[l][j])));
        bad = bad.either(qj.finite_positive().not());
        largest = largest.running_max(*qj);
    }
    // Load: weights relative to the largest, the weighted centroid, centred points.
    let (mut biggest, mut centroid, mut total) = (zero, [zero; D], zero);
    for j in 0..m {
        let qj = q[j] / largest;
        bad = bad.either(qj.finite_positive().not());
        for c in 0..D {
            let v = V::new(each(|l| p[l][j][c]));
            bad = bad.either(v.finite().not());
            biggest = biggest.running_max(v.abs());
            centroid[c] = qj * v + centroid[c];
            pts[j][c] = v;
        }
        total = total + qj;
        q[j] = qj;
    }
    let mut ok = bad.not().and(unit_scale(biggest));
    for c in centroid.iter_mut() {
        *c = *c / total;
    }
    let mut extent = zero;
    for p in pts[..m].iter_mut() {
        for c in 0..D {
            p[c] = p[c] - centroid[c];
            extent = extent.running_max(p[c].abs());
        }
    }
    let mut qp = [zero; D];
    for (p, qj) in pts[..m].iter().zip(q[..m].iter_mut()) {
        *qj = *qj / total;
        for c in 0..D {
            qp[c] = *qj * p[c] + qp[c];
        }
    }
    // The scale, and the collinearity test along the farthest point.
    let mut scale2 = zero;
    let mut e = [zero; D];
    for p in &pts[..m] {
        let farther = scale2.lt(dot(p, p));
        scale2 = dot(p, p).or(farther, scale2);
        e = select(p, farther, &e);
    }
    let scale = scale2.sqrt();
    let snap = COINCIDENT_RTOL * scale;
    let floor = GAP_FLOOR * scale;
    for c in e.iter_mut() {
        *c = *c / scale;
    }
    let mut off_line2 = zero;
    for p in &pts[..m] {
        let s = dot(p, &e);
        let r: P<D> = each_of(zero, |c| p[c] - e[c] * s);
        off_line2 = off_line2.running_max(dot(&r, &r));
    }
    let flat = FLAT_RTOL * scale;
    let collinear = off_line2.le(flat * flat);
    ok = ok
        .and(unit_scale(extent))
        .and(zero.lt(extent))
        .and(collinear.not());
    // Screening: the data point with the least objective.
    let mut fk = [zero; MAX_POINTS];
    for a in 0..m {
        // fk[a] is still 0 here (later points add to it later): its sum stays in a register.
        let mut fa = fk[a];
        for b in 0..a {
            let d = norm(&sub(&pts[a], &pts[b]));
            fa = fa + q[b] * d;
            fk[b] = fk[b] + q[a] * d;
        }
        fk[a] = fa;
    }
    if lin.given {
        for (f, p) in fk[..m].iter_mut().zip(&pts[..m]) {
            *f = *f + lin.dot(p);
        }
    }
    // The first least, as `argmin`: the vertex test there.
    let (mut least, mut pk) = (V::splat(f64::INFINITY), pts[0]);
    for (f, p) in fk[..m].iter().zip(&pts[..m]) {
        let better = f.lt(least);
        least = f.or(better, least);
        pk = select(p, better, &pk);
    }
    let mut r: P<D> = each_of(zero, |c| -lin.lanes[c]);
    let (mut eta, mut wsum, mut maxd) = (zero, zero, zero);
    let mut f = lin.dot(&pk);
    // The smallest index of the points exactly at the vertex (where f is evaluated), and
    // `sum q_j d_j` over the points merged into it though not at it (as `vertex_check`).
    let mut first = V::splat(f64::INFINITY);
    let mut merged = zero;
    for (j, (p, &qj)) in pts[..m].iter().zip(&q[..m]).enumerate() {
        let diff = sub(p, &pk);
        let d = norm(&diff);
        f = f + qj * d;
        maxd = maxd.running_max(d);
        let at = d.le(snap);
        eta = (eta + qj).or(at, eta);
        merged = (merged + qj * d).or(at, merged);
        first = first.running_min(V::splat(j as f64)).or(d.le(zero), first);
        let w = qj / d;
        for c in 0..D {
            r[c] = r[c].or(at, w * diff[c] + r[c]);
        }
        wsum = wsum.or(at, wsum + w);
    }
    let rn = norm(&r);
    let shorten = -((1.0 - eta / rn).max(zero));
    let g: P<D> = each_of(zero, |c| r[c] * shorten);
    let gap = zero.or(rn.le(eta), gap_from(&lin, &g, f, &pk, maxd, &qp)) + merged * 2.0;
    let distance = f - lin.dot(&pk);
    let converged = gap.le((opts.tol * distance).max(floor));
    let step = (rn - eta) / (rn * wsum);
    let start: P<D> = each_of(zero, |c| pk[c] + r[c] * step);
    for l in 0..real {
        let i = sets.start + l;
        // Weights over many decades (among them weights that are no float relative to the
        // largest): the one-set path prices them in the caller's units.
        if !ok.has(l) || block.weights.of(i, m).is_some_and(wide_weights) {
            block.one_set(i);
            continue;
        }
        let frame = Frame {
            set: i,
            centroid: each_of(0.0, |c| centroid[c].at(l)),
            total: total.at(l) * largest.at(l),
            floor: floor.at(l),
        };
        if converged.has(l) {
            let sol = Solution {
                fun: f.at(l),
                gap: gap.at(l),
                nit: 0,
                vertex: first.at(l) as i64,
                unique: true,
                status: Status::Vertex,
            };
            block.finish(&frame, [0.0; D], sol);
            continue;
        }
        group.frame[l] = frame;
        group.ready.push(l);
    }
    group.sets.qp = qp;
    group.sets.snap = snap;
    group.sets.scale = scale;
    group.start = start;
}
