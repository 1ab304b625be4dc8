//! Particle state, structure of arrays: one `Vec` per quantity, indexed by the particle's current
//! slot. Slots are re-ordered (by neighbour-grid cell) at rebuilds; `id` is the stable identity.

use super::sleep::SleepState;
use super::vec3::Vec3;
use uq_base::InputError;
use serde::{Deserialize, Serialize};

/// A sphere to add to a world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticleSpec {
    pub position: Vec3,
    pub radius: f64,
    /// [kg/m^3]
    pub density: f64,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
}

impl ParticleSpec {
    /// A sphere at rest.
    pub fn new(position: Vec3, radius: f64, density: f64) -> ParticleSpec {
        ParticleSpec { position, radius, density, velocity: Vec3::ZERO, angular_velocity: Vec3::ZERO }
    }

    pub fn with_velocity(mut self, v: Vec3) -> ParticleSpec {
        self.velocity = v;
        self
    }

    pub fn with_angular_velocity(mut self, w: Vec3) -> ParticleSpec {
        self.angular_velocity = w;
        self
    }

    /// Checks radius, density and finiteness; `index` names the particle in the error.
    pub fn validate(&self, index: usize) -> Result<(), InputError> {
        let field = |name: &str| format!("particles[{index}].{name}");
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(InputError::new(field("radius"), format!("{} is outside the allowed range (0, inf)", self.radius)));
        }
        if !(self.density > 0.0 && self.density.is_finite()) {
            return Err(InputError::new(field("density"), format!("{} is outside the allowed range (0, inf)", self.density)));
        }
        for (name, v) in [("position", self.position), ("velocity", self.velocity), ("angular_velocity", self.angular_velocity)] {
            if !v.is_finite() {
                return Err(InputError::new(field(name), format!("{v:?} must be finite")));
            }
        }
        Ok(())
    }

    pub fn mass(&self) -> f64 {
        self.density * 4.0 / 3.0 * std::f64::consts::PI * self.radius.powi(3)
    }
}

/// The particles of a world (solid spheres: moment of inertia `2/5 m r^2`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Particles {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    /// Velocity predicted at the end of the current step (`v(t+dt/2) + a(t) dt/2`), written by
    /// the drift and read by the normal dashpot (makes its error second order in `dt`).
    pub velocity_predicted: Vec<Vec3>,
    pub angular_velocity: Vec<Vec3>,
    /// Contact forces of the last evaluation (gravity is applied separately).
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub inv_radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    pub inertia: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    pub id: Vec<u64>,
    /// Who sleeps ([`super::sleep`]); empty in a state stored before sleeping existed.
    #[serde(default)]
    pub sleep: SleepState,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// The particles of `specs`, with ids `0..`, as a world would hold them before its first step
    /// (for deriving a world's time scales without building it: [`crate::timestep::timing`]).
    pub fn from_specs(specs: &[ParticleSpec]) -> Particles {
        let mut p = Particles::default();
        for (i, s) in specs.iter().enumerate() {
            p.push(s, i as u64);
        }
        p
    }

    pub(crate) fn push(&mut self, s: &ParticleSpec, id: u64) {
        let m = s.mass();
        let inertia = 0.4 * m * s.radius * s.radius;
        self.position.push(s.position);
        self.velocity.push(s.velocity);
        self.velocity_predicted.push(s.velocity);
        self.angular_velocity.push(s.angular_velocity);
        self.force.push(Vec3::ZERO);
        self.torque.push(Vec3::ZERO);
        self.radius.push(s.radius);
        self.inv_radius.push(1.0 / s.radius);
        self.mass.push(m);
        self.inv_mass.push(1.0 / m);
        self.inertia.push(inertia);
        self.inv_inertia.push(1.0 / inertia);
        self.id.push(id);
        self.sleep.fit(self.len() - 1);
        self.sleep.asleep.push(false);
        self.sleep.still.push(0);
        self.sleep.anchor.push(s.position);
    }

    /// Keeps the slots `order` (new slot k holds old slot `order[k]`), dropping the others.
    pub(crate) fn reorder(&mut self, order: &[u32]) {
        self.sleep.fit(self.len());
        fn take<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let new: Vec<T> = order.iter().map(|&o| v[o as usize]).collect();
            *v = new;
        }
        take(&mut self.position, order);
        take(&mut self.velocity, order);
        take(&mut self.velocity_predicted, order);
        take(&mut self.angular_velocity, order);
        take(&mut self.force, order);
        take(&mut self.torque, order);
        take(&mut self.radius, order);
        take(&mut self.inv_radius, order);
        take(&mut self.mass, order);
        take(&mut self.inv_mass, order);
        take(&mut self.inertia, order);
        take(&mut self.inv_inertia, order);
        take(&mut self.id, order);
        take(&mut self.sleep.asleep, order);
        take(&mut self.sleep.still, order);
        take(&mut self.sleep.anchor, order);
    }

    /// Heap bytes held (capacity, not length).
    pub fn heap_bytes(&self) -> usize {
        let v3 = std::mem::size_of::<Vec3>();
        v3 * (self.position.capacity()
            + self.velocity.capacity()
            + self.velocity_predicted.capacity()
            + self.angular_velocity.capacity()
            + self.force.capacity()
            + self.torque.capacity())
            + 8 * (self.radius.capacity()
                + self.inv_radius.capacity()
                + self.mass.capacity()
                + self.inv_mass.capacity()
                + self.inertia.capacity()
                + self.inv_inertia.capacity()
                + self.id.capacity())
            + self.sleep.asleep.capacity()
            + 4 * self.sleep.still.capacity()
            + v3 * self.sleep.anchor.capacity()
    }
}
