//! Newton's step of the one-set solver ([`Work`]), the formula the lanes use in each lane.

use super::{Eval, Work};
use crate::median::Vector;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim};

impl<D: Dim> Work<D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// Newton's step `H^-1 g` of `H = winv I - outer` (the lower triangle of `outer` read),
    /// where H is positive definite and the step finite. In 2-D and 3-D by the adjugate: one
    /// division and a short chain of dependent steps (the iteration waits on this chain), the
    /// lanes' formula to the bit; H is positive definite where its leading minors are. In more
    /// dimensions by Cholesky's factorization.
    pub(super) fn newton_step(&self, cur: &Eval<D>) -> Option<Vector<D>> {
        let o = &cur.outer;
        let g = &cur.g;
        let mut dx = self.zeros();
        match self.dim.value() {
            2 => {
                let h00 = -o[(0, 0)] + cur.winv;
                let h10 = -o[(1, 0)];
                let h11 = -o[(1, 1)] + cur.winv;
                let det = h00 * h11 - h10 * h10;
                dx[0] = (h11 * g[0] - h10 * g[1]) / det;
                dx[1] = (h00 * g[1] - h10 * g[0]) / det;
                if !(0.0 < h00 && 0.0 < det) {
                    return None;
                }
            }
            3 => {
                let h00 = -o[(0, 0)] + cur.winv;
                let h10 = -o[(1, 0)];
                let h11 = -o[(1, 1)] + cur.winv;
                let h20 = -o[(2, 0)];
                let h21 = -o[(2, 1)];
                let h22 = -o[(2, 2)] + cur.winv;
                let minor = h00 * h11 - h10 * h10;
                let c00 = h11 * h22 - h21 * h21;
                let c01 = h20 * h21 - h10 * h22;
                let c02 = h10 * h21 - h11 * h20;
                let c11 = h00 * h22 - h20 * h20;
                let c12 = h10 * h20 - h00 * h21;
                let det = h00 * c00 + h10 * c01 + h20 * c02;
                dx[0] = (c00 * g[0] + c01 * g[1] + c02 * g[2]) / det;
                dx[1] = (c01 * g[0] + c11 * g[1] + c12 * g[2]) / det;
                dx[2] = (c02 * g[0] + c12 * g[1] + minor * g[2]) / det;
                if !(0.0 < h00 && 0.0 < minor && 0.0 < det) {
                    return None;
                }
            }
            _ => {
                // Lower triangle of winv I - outer: all that the factorization reads.
                let mut hess = -o;
                for i in 0..self.dim.value() {
                    hess[(i, i)] += cur.winv;
                }
                dx = hess.cholesky()?.solve(g);
            }
        }
        dx.iter().all(|v| v.is_finite()).then_some(dx)
    }
}
