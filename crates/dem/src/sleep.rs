//! Sleeping: a particle that has stayed still for a while is frozen until something moving comes
//! near it. A frozen (sleeping) particle is not integrated, and its contacts with other sleeping
//! particles and with walls are not evaluated; its contacts with awake particles are, so an
//! awake particle feels a sleeping one as a fixed body.
//!
//! Why: most of a discharge's particle-steps are spent on the heap's interior, which rests while
//! the slope sheds avalanches for seconds, and on the rest rule's hold, during which nothing
//! moves. The approximation is that a still particle stays still until a moving one is within
//! its neighbour-list skin: a frozen region cannot creep or fail on its own. So it is off unless
//! asked for, and how much it moves a result is a numerical setting to be studied like `dt`
//! (docs/numerics.md).
//!
//! The rule, checked every `check_steps` steps before the force evaluation:
//! - a particle is *still* while its speed and its surface speed `r |w|` are both below `speed`
//!   and (if `distance` > 0) it stays within `distance` of where its stillness began (its
//!   anchor): the speed bound passes the heap's elastic jiggle, the distance catches slow creep;
//! - an awake particle still at every check for `time` falls asleep: its velocity and spin are
//!   set to zero (their kinetic energy is booked as dissipated) and it stays where it is;
//! - a sleeping particle wakes when a listed neighbour (one within contact distance plus the
//!   skin at the last rebuild) is awake and not still at this check, or when it is listed
//!   against a moving wall; an awake particle listed against a moving wall never falls asleep.
//!
//! Waking before the force evaluation gives the woken particle this step's full forces, so its
//! first kick is that of a particle that was at rest where it is. Nothing here is random: the
//! same run sleeps and wakes the same particles at the same steps.

use super::neighbour::NeighbourList;
use super::particles::Particles;
use super::vec3::Vec3;
use super::walls::Wall;
use uq_base::InputError;
use serde::{Deserialize, Serialize};

/// When particles fall asleep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SleepSettings {
    /// A particle is still while `|v|` and `r |w|` are below this [m/s], in `(0, inf)`.
    pub speed: f64,
    /// ... and while it stays within this distance of where its stillness began [m], in
    /// `[0, inf)`; 0 sets no such bound.
    #[serde(default)]
    pub distance: f64,
    /// How long a particle must stay still before it sleeps [s], in `[0, inf)`.
    pub time: f64,
    /// Steps between checks, in `[1, inf)`: a sleeping particle wakes at most this many steps
    /// after a moving one comes within the skin.
    pub check_steps: u64,
}

impl SleepSettings {
    pub(crate) fn validate(&self) -> Result<(), InputError> {
        if !(self.speed > 0.0 && self.speed.is_finite()) {
            return Err(InputError::new("sleep.speed", format!("{} is outside the allowed range (0, inf)", self.speed)));
        }
        if !(self.distance >= 0.0 && self.distance.is_finite()) {
            return Err(InputError::new("sleep.distance", format!("{} is outside the allowed range [0, inf)", self.distance)));
        }
        if !(self.time >= 0.0 && self.time.is_finite()) {
            return Err(InputError::new("sleep.time", format!("{} is outside the allowed range [0, inf)", self.time)));
        }
        if self.check_steps == 0 {
            return Err(InputError::new("sleep.check_steps", "0 is outside the allowed range [1, inf)"));
        }
        Ok(())
    }
}

/// Per-particle sleep state, beside the other particle arrays (re-ordered with them).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SleepState {
    pub asleep: Vec<bool>,
    /// Consecutive checks at which the particle was still.
    pub still: Vec<u32>,
    /// Where the particle was when its stillness began.
    #[serde(default)]
    pub anchor: Vec<Vec3>,
}

impl SleepState {
    /// Sizes the arrays to `n` particles, all awake, if they are not (a state stored before
    /// sleeping existed has none).
    pub(crate) fn fit(&mut self, n: usize) {
        if self.asleep.len() != n || self.still.len() != n || self.anchor.len() != n {
            self.asleep = vec![false; n];
            self.still = vec![0; n];
            // No particle is still yet, so the first check moves every anchor.
            self.anchor = vec![Vec3::ZERO; n];
        }
    }

    pub(crate) fn wake_all(&mut self) {
        self.asleep.iter_mut().for_each(|a| *a = false);
        self.still.iter_mut().for_each(|s| *s = 0);
    }

    pub fn count(&self) -> usize {
        self.asleep.iter().filter(|&&a| a).count()
    }
}

/// What one check did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Check {
    /// Particles asleep after the check.
    pub asleep: usize,
    /// Kinetic energy of the particles that fell asleep [J].
    pub energy: f64,
}

/// One check of the rule (see the module's docs). `moving` is scratch, kept by the caller.
pub(crate) fn check(p: &mut Particles, nl: &NeighbourList, walls: &[Option<Wall>], s: &SleepSettings, dt: f64, moving: &mut Vec<bool>) -> Check {
    let n = p.len();
    p.sleep.fit(n);
    let v2 = s.speed * s.speed;
    let d2 = if s.distance > 0.0 { s.distance * s.distance } else { f64::INFINITY };
    let sl = &mut p.sleep;
    moving.clear();
    moving.extend((0..n).map(|i| {
        let fast = p.velocity[i].norm2() >= v2 || p.angular_velocity[i].norm2() * (p.radius[i] * p.radius[i]) >= v2;
        let strayed = (p.position[i] - sl.anchor[i]).norm2() > d2;
        !sl.asleep[i] && (fast || strayed)
    }));
    for i in 0..n {
        for k in nl.row_start[i] as usize..nl.row_start[i + 1] as usize {
            let j = nl.nbr[k] as usize;
            if moving[j] && sl.asleep[i] {
                (sl.asleep[i], sl.still[i]) = (false, 0);
            } else if moving[i] && sl.asleep[j] {
                (sl.asleep[j], sl.still[j]) = (false, 0);
            }
        }
    }
    // Near a moving wall nothing sleeps: `still` restarts, and a sleeping particle wakes.
    for (w, wall) in walls.iter().enumerate() {
        if wall.as_ref().is_none_or(|w| w.velocity == Vec3::ZERO) {
            continue;
        }
        for k in nl.wall_start[w] as usize..nl.wall_start[w + 1] as usize {
            let i = nl.wall_particle[k] as usize;
            sl.asleep[i] = false;
            sl.still[i] = 0;
            // Marked moving so the pass below does not count it still.
            moving[i] = true;
        }
    }
    let needed = (s.time / (s.check_steps as f64 * dt)).ceil().max(1.0) as u32;
    let mut out = Check::default();
    #[allow(clippy::needless_range_loop)] // one index over several arrays (SoA)
    for i in 0..n {
        if sl.asleep[i] {
            out.asleep += 1;
            continue;
        }
        if moving[i] {
            // Its stillness, if any, begins again from here.
            sl.still[i] = 0;
            sl.anchor[i] = p.position[i];
            continue;
        }
        sl.still[i] = sl.still[i].saturating_add(1);
        if sl.still[i] >= needed {
            sl.asleep[i] = true;
            out.asleep += 1;
            out.energy += 0.5 * (p.mass[i] * p.velocity[i].norm2() + p.inertia[i] * p.angular_velocity[i].norm2());
            p.velocity[i] = Vec3::ZERO;
            p.velocity_predicted[i] = Vec3::ZERO;
            p.angular_velocity[i] = Vec3::ZERO;
        }
    }
    out
}
