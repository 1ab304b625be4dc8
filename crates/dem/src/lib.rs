//! The DEM engine for spheres: a pure library (no files, no threads of its own, no CLI types).
//!
//! Laid out by stage, each file one concept:
//! - state: [`vec3`], [`particles`], [`walls`];
//! - physics of a pair, as Yade splits it: [`contact_geometry`] (shape pair -> normal, overlap),
//!   [`material`] (material pair -> stiffness, damping, friction; built once per world from
//!   [`restitution`]), [`contact_law`] (geometry + physics + [`contact_history`] -> forces),
//!   [`rolling_resistance`] (the optional rolling torque);
//! - search: [`neighbour`] (cell grid + Verlet half list with skin, history beside the pairs);
//! - the step: [`integrator`] (velocity Verlet), [`timestep`] (collision time, critical step),
//!   [`guards`] (stability), [`counters`] (per-stage timers), [`world`] (the ordered stages),
//!   [`sleep`] (optional: particles that stay still are frozen until something moves near them);
//! - [`isa`]: the hot loops compiled for the baseline and for AVX2, chosen at run time.
//!
//! Start at [`World::new`] with a [`WorldConfig`] and a slice of [`ParticleSpec`].

// Validations are written `!(x > 0.0)` on purpose: a NaN must fail them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod contact_geometry;
pub mod contact_history;
pub mod contact_law;
pub mod counters;
pub mod guards;
pub mod integrator;
mod interactions;
pub mod isa;
pub mod lanes;
pub mod material;
pub mod neighbour;
pub mod particles;
pub mod restitution;
pub mod rolling_resistance;
pub mod sleep;
pub mod timestep;
pub mod vec3;
pub mod walls;
pub mod world;

pub use counters::Counters;
pub use guards::{EnergyLedger, GuardSettings, Unstable};
pub use material::{ContactParams, MaterialTable, Stiffness};
pub use particles::{ParticleSpec, Particles};
pub use restitution::DampingRelation;
pub use sleep::SleepSettings;
pub use timestep::{TimeStep, Timing};
pub use vec3::Vec3;
pub use walls::{Wall, WallId};
pub use world::{ParticleView, World, WorldConfig};
