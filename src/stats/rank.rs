//! Ranks with ties by average rank (mid-ranks), also of a bootstrap resample without re-sorting.

/// Mid-ranks `1..=n` of `x`: tied values share the average of the ranks they span.
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    RankOrder::new(x).weighted_ranks(&vec![1.0; x.len()], &mut out);
    out
}

/// A sample's sort order and tie runs, computed once so that the mid-ranks of any resample of it
/// cost `O(n)`.
#[derive(Debug, Clone)]
pub struct RankOrder {
    /// Indices of `x` in ascending order of value.
    order: Vec<usize>,
    /// `order[runs[t]..runs[t + 1]]` are the indices of the `t`-th group of equal values.
    runs: Vec<usize>,
}

impl RankOrder {
    /// Sorts `x` (NaN sorts last; rank finite values only).
    pub fn new(x: &[f64]) -> Self {
        let mut order: Vec<usize> = (0..x.len()).collect();
        order.sort_unstable_by(|&a, &b| x[a].total_cmp(&x[b]));
        let mut runs = vec![0];
        for k in 1..order.len() {
            if x[order[k]] != x[order[k - 1]] {
                runs.push(k);
            }
        }
        runs.push(order.len());
        RankOrder { order, runs }
    }

    /// The mid-ranks of the resample that holds item `i` `w[i]` times, written to `out[i]`: every
    /// copy of item `i` ties with every item of equal value, so its rank is the count below its
    /// tie group plus `(group weight + 1) / 2`. With all weights 1 these are the ordinary mid-ranks.
    pub fn weighted_ranks(&self, w: &[f64], out: &mut [f64]) {
        let mut below = 0.0;
        for run in self.runs.windows(2) {
            let members = &self.order[run[0]..run[1]];
            let weight: f64 = members.iter().map(|&i| w[i]).sum();
            let rank = below + 0.5 * (weight + 1.0);
            for &i in members {
                out[i] = rank;
            }
            below += weight;
        }
    }
}
