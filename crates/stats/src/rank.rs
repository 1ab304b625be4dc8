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
    /// Indices of `x` in ascending order of value (`u32` halves the memory the scan streams).
    order: Vec<u32>,
    /// `tied[k]`: whether `order[k]` has the same value as `order[k + 1]`.
    tied: Vec<bool>,
}

impl RankOrder {
    /// Sorts `x` (NaN sorts last; rank finite values only). At most `u32::MAX` values.
    pub fn new(x: &[f64]) -> Self {
        assert!(x.len() <= u32::MAX as usize, "too many values to rank");
        let mut order: Vec<u32> = (0..x.len() as u32).collect();
        order.sort_unstable_by(|&a, &b| x[a as usize].total_cmp(&x[b as usize]));
        let tied = (0..order.len())
            .map(|k| k + 1 < order.len() && x[order[k] as usize] == x[order[k + 1] as usize])
            .collect();
        RankOrder { order, tied }
    }

    /// The mid-ranks of the resample that holds item `i` `w[i]` times, written to `out[i]`: every
    /// copy of item `i` ties with every item of equal value, so its rank is the count below its
    /// tie group plus `(group weight + 1) / 2`. With all weights 1 these are the ordinary mid-ranks.
    pub fn weighted_ranks(&self, w: &[f64], out: &mut [f64]) {
        let mut below = 0.0;
        let mut start = 0;
        while start < self.order.len() {
            // the tie group order[start..=end]; almost always a single item
            let mut end = start;
            let mut weight = w[self.order[start] as usize];
            while self.tied[end] {
                end += 1;
                weight += w[self.order[end] as usize];
            }
            let rank = below + 0.5 * (weight + 1.0);
            for &i in &self.order[start..=end] {
                out[i as usize] = rank;
            }
            below += weight;
            start = end + 1;
        }
    }
}
