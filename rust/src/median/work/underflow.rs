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
            let big = diff.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if big > 0.0 {
                let norm = diff
                    .iter()
                    .map(|v| (v / big) * (v / big))
                    .sum::<f64>()
                    .sqrt();
                part += wj * big * norm;
            }
        }
    }
    part
}
