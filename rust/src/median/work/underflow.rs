//! Weights too small to be a float beside the largest: the working set leaves their points
//! out, and the caller's objective and gap add them back.

/// Whether some positive weight of `w` is 0 relative to the largest (a ratio below the
/// smallest subnormal): the working set leaves that point out.
pub(in crate::median) fn has_underflowed(w: &[f64]) -> bool {
    let largest = w.iter().fold(0.0f64, |m, &v| m.max(v));
    w.iter().any(|&v| v > 0.0 && v / largest == 0.0)
}

/// `sum w_j |P_j - x|` over the points [`has_underflowed`] leaves out, in the caller's units
/// (each distance in units of a power of two near its largest component).
pub(in crate::median) fn underflowed_part(pts: &[f64], w: &[f64], x: &[f64]) -> f64 {
    if !has_underflowed(w) {
        return 0.0;
    }
    let largest = w.iter().fold(0.0f64, |m, &v| m.max(v));
    let d = x.len();
    let mut diff = vec![0.0; d];
    let mut part = 0.0;
    for (row, &wj) in pts.chunks(d).zip(w) {
        if wj > 0.0 && wj / largest == 0.0 {
            diff.iter_mut()
                .zip(row.iter().zip(x))
                .for_each(|(o, (p, x))| *o = p - x);
            if let Some((big, norm)) = scaled_norm(&diff) {
                part += wj * big * norm;
            }
        }
    }
    part
}

/// The length of `v` as its largest component `big` and `|v| / big` (no square overflows
/// or underflows); None for the zero vector.
fn scaled_norm(v: &[f64]) -> Option<(f64, f64)> {
    let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (big > 0.0).then(|| {
        (
            big,
            v.iter().map(|x| (x / big) * (x / big)).sum::<f64>().sqrt(),
        )
    })
}

/// Whether the positive weights of `w` span more than 30 decades: then a product of a
/// small weight and a short distance, each relative to the set's largest, can underflow
/// in the working frame while the caller's product is a float.
pub(in crate::median) fn wide_weights(w: &[f64]) -> bool {
    let (lo, hi) = w.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
        if v > 0.0 {
            (lo.min(v), hi.max(v))
        } else {
            (lo, hi)
        }
    });
    hi > 0.0 && lo < 1e-30 * hi
}

/// `sum w_j |P_j - x|` in the caller's units, term by term (each distance from halved
/// coordinates, so that no difference overflows): +inf only where the objective is beyond
/// the float range.
fn caller_objective(pts: &[f64], w: &[f64], x: &[f64]) -> f64 {
    let d = x.len();
    let mut diff = vec![0.0; d];
    let mut total = 0.0;
    for (row, &wj) in pts.chunks(d).zip(w) {
        if wj == 0.0 {
            continue;
        }
        diff.iter_mut()
            .zip(row.iter().zip(x))
            .for_each(|(o, (p, x))| *o = 0.5 * p - 0.5 * x);
        if let Some((big, norm)) = scaled_norm(&diff) {
            // w (2 big norm), multiplied so that it overflows only with the term itself.
            total += wj * big * norm * 2.0;
        }
    }
    total
}

/// The point whose weight exceeds all the others together (then it is the unique median:
/// `|sum_{j != k} w_j u_j| <= sum_{j != k} w_j < w_k`), the caller's first index of it.
fn majority(pts: &[f64], w: &[f64], d: usize) -> Option<usize> {
    let k = (0..w.len()).max_by(|&a, &b| w[a].total_cmp(&w[b]))?;
    let others: f64 = w
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != k)
        .map(|(_, v)| v)
        .sum();
    if !(w[k] > others) {
        return None;
    }
    let at = &pts[k * d..(k + 1) * d];
    (0..w.len()).find(|&j| &pts[j * d..(j + 1) * d] == at)
}

/// A set whose weights span many decades (`wide_weights`), priced in the caller's units: a
/// small weight times a short distance can underflow in the working frame. A weight that
/// outweighs all others is the answer (the frame can merge its point with a lighter one near
/// the float limit); otherwise the objective is summed again, the gap widened by what it
/// adds so that `fun - gap` stays the certified lower bound (+inf, refused by the caller,
/// where the objective itself is beyond the float range).
pub(in crate::median) fn reprice(
    pts: &[f64],
    w: &[f64],
    linear: bool,
    x: &mut [f64],
    segment: &mut [f64],
    sol: &mut super::super::Solution,
) {
    let d = x.len();
    if let Some(k) = (!linear).then(|| majority(pts, w, d)).flatten() {
        x.copy_from_slice(&pts[k * d..(k + 1) * d]);
        segment[..d].copy_from_slice(x);
        segment[d..].copy_from_slice(x);
        let fun = caller_objective(pts, w, x);
        *sol = super::super::Solution {
            fun,
            // The rounding of M terms and their sum.
            gap: fun * (w.len() + d) as f64 * f64::EPSILON,
            nit: 0,
            vertex: k as i64,
            unique: true,
            status: super::super::Status::Vertex,
        };
    } else {
        let exact = caller_objective(pts, w, x);
        sol.gap += (exact - sol.fun).max(0.0);
        sol.fun = exact;
    }
}
