//! The rest rule: kinetic energy per particle below the threshold and the count unchanged, both
//! held for the hold time (docs/physics.md, Rest rule).

use super::*;

/// The rest rule: energy below the threshold and the count unchanged, both held for `hold`.
pub(super) struct RestRule {
    pub(super) threshold: f64,
    pub(super) hold: f64,
    pub(super) since: Option<f64>,
    pub(super) last_n: usize,
}

impl RestRule {
    pub(super) fn new(s: &SceneConfig) -> Self {
        RestRule { threshold: s.rest.ke_per_particle, hold: s.rest.hold, since: None, last_n: usize::MAX }
    }

    pub(super) fn at_rest(&mut self, t: f64, ke_per_particle: f64, n: usize) -> bool {
        if ke_per_particle <= self.threshold && n == self.last_n {
            let since = *self.since.get_or_insert(t);
            t - since >= self.hold - 1e-12
        } else {
            // The hold starts at this check: the state now is the first that satisfies the rule.
            self.since = (ke_per_particle <= self.threshold).then_some(t);
            self.last_n = n;
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_needs_low_energy_and_a_steady_count_for_the_whole_hold() {
        let mut r = RestRule { threshold: 1.0, hold: 0.5, since: None, last_n: usize::MAX };
        // Quiet from t = 0.1 with 10 particles: at rest at 0.6, not before.
        assert!(!r.at_rest(0.1, 0.5, 10));
        assert!(!r.at_rest(0.4, 0.5, 10));
        assert!(r.at_rest(0.6, 0.5, 10));
        // A particle leaving restarts the hold, energy or not; so does a burst of energy.
        let mut r = RestRule { threshold: 1.0, hold: 0.5, since: None, last_n: usize::MAX };
        assert!(!r.at_rest(0.1, 0.5, 10));
        assert!(!r.at_rest(0.3, 0.5, 9));
        assert!(!r.at_rest(0.7, 0.5, 9));
        assert!(r.at_rest(0.8, 0.5, 9));
        assert!(!r.at_rest(0.9, 2.0, 9));
        assert!(!r.at_rest(1.0, 0.5, 9));
        assert!(!r.at_rest(1.4, 0.5, 9));
        assert!(r.at_rest(1.5, 0.5, 9));
    }
}
