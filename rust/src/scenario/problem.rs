//! The command model: M formations, the command multiset H and the allowed starts.

use crate::error::{fail, Result};

/// The command model: M formations, the multiset H (0-based) and the allowed starts.
#[derive(Clone, Debug)]
pub struct Problem {
    pub(super) m: usize,
    /// H sorted ascending: the first permutation in lexicographic order.
    pub(super) sorted: Vec<u8>,
    pub(super) counts: Vec<u32>,
    pub(super) starts: Vec<u8>,
}

impl Problem {
    /// `commands` and `starts` are 0-based formation indices below `m` (at most 255 formations).
    pub fn new(m: usize, commands: &[usize], starts: &[usize]) -> Result<Self> {
        if m == 0 || m > 255 {
            return fail(
                "slots",
                format!("the number of formations must be 1..=255, got {m}"),
            );
        }
        if commands.is_empty() {
            return fail("commands", "at least one command is needed");
        }
        if starts.is_empty() {
            return fail("starts", "at least one start formation is needed");
        }
        if let Some(&c) = commands.iter().find(|&&c| c >= m) {
            return fail(
                "commands",
                format!("formation {} does not exist (there are {m})", c + 1),
            );
        }
        if let Some(&s) = starts.iter().find(|&&s| s >= m) {
            return fail(
                "starts",
                format!("formation {} does not exist (there are {m})", s + 1),
            );
        }
        let mut counts = vec![0u32; m];
        commands.iter().for_each(|&c| counts[c] += 1);
        let mut sorted: Vec<u8> = commands.iter().map(|&c| c as u8).collect();
        sorted.sort_unstable();
        let mut starts: Vec<u8> = starts.iter().map(|&s| s as u8).collect();
        starts.sort_unstable();
        starts.dedup();
        Ok(Problem {
            m,
            sorted,
            counts,
            starts,
        })
    }

    pub fn m(&self) -> usize {
        self.m
    }

    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    pub fn counts(&self) -> &[u32] {
        &self.counts
    }

    pub fn starts(&self) -> &[u8] {
        &self.starts
    }

    /// `N_s = M_s * L! / prod_j n_j!` when it fits in a u128 (the Python layer has the exact count).
    pub fn count(&self) -> Option<u128> {
        multinomial(&self.counts)?.checked_mul(self.starts.len() as u128)
    }

    /// The scenarios of one task: the distinct orderings of what its prefix leaves (u128::MAX
    /// when that does not fit).
    pub fn count_task(&self, task: &super::Task) -> u128 {
        let mut left = self.counts.clone();
        task.prefix.iter().for_each(|&x| left[x as usize] -= 1);
        multinomial(&left).unwrap_or(u128::MAX)
    }
}

/// `(sum n)! / prod n_j!` as a product of binomials, each exact; None on overflow.
fn multinomial(counts: &[u32]) -> Option<u128> {
    let mut total: u128 = 1;
    let mut placed: u128 = 0;
    for &n in counts {
        for i in 1..=n as u128 {
            placed += 1;
            // total * placed / i stays exact: the running value is C(placed, i) * previous.
            let g = gcd(total, i);
            total = (total / g).checked_mul(placed / (i / g))?;
        }
    }
    Some(total)
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}
