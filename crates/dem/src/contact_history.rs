//! The per-contact memory of the tangential law, and how it is carried across neighbour-list
//! rebuilds, re-sorting and particle removal.
//!
//! History lives beside the pair entries of the neighbour list (no hash map in the force loop).
//! Before a rebuild the touching contacts are saved by particle index; after it they are mapped
//! through the old-to-new index permutation and written into the new pair entries.

use super::vec3::Vec3;
use serde::{Deserialize, Serialize};

/// State of one contact's tangential spring.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TangentialState {
    /// The stored spring force on the list's first body (`i` of a pair, the particle of a wall pair).
    pub spring: Vec3,
    /// Sliding (dynamic friction) rather than sticking.
    pub sliding: bool,
    /// The bodies overlapped at the last force evaluation (the spring is meaningful).
    pub touching: bool,
}

/// A touching particle-particle contact, saved by old indices across a rebuild.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SavedPair {
    pub i: u32,
    pub j: u32,
    pub state: TangentialState,
}

/// A touching particle-wall contact, saved by wall slot and old particle index.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SavedWallPair {
    pub wall: u32,
    pub particle: u32,
    pub state: TangentialState,
}

/// Marks a particle as gone in an old-to-new index map.
pub(crate) const REMOVED: u32 = u32::MAX;

impl SavedPair {
    /// The pair in new indices with `i < j` (the spring acts on `i`, so a swap flips its sign);
    /// `None` if either particle was removed.
    pub fn remap(&self, old_to_new: &[u32]) -> Option<(u32, u32, TangentialState)> {
        let (a, b) = (old_to_new[self.i as usize], old_to_new[self.j as usize]);
        if a == REMOVED || b == REMOVED {
            return None;
        }
        if a < b {
            Some((a, b, self.state))
        } else {
            let mut s = self.state;
            s.spring = -s.spring;
            Some((b, a, s))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remap_keeps_order_flips_spring_on_swap_and_drops_removed() {
        let st = TangentialState { spring: Vec3::new(1.0, -2.0, 3.0), sliding: true, touching: true };
        let saved = SavedPair { i: 0, j: 2, state: st };
        // Order kept.
        assert_eq!(saved.remap(&[5, 9, 7]), Some((5, 7, st)));
        // Order swapped: the spring acts on the new first body, which is the old second one.
        let (a, b, s) = saved.remap(&[7, 9, 5]).unwrap();
        assert_eq!((a, b), (5, 7));
        assert_eq!(s.spring, -st.spring);
        assert!(s.sliding && s.touching);
        assert_eq!(saved.remap(&[REMOVED, 0, 1]), None);
    }
}
