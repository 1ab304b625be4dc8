//! One snapshot of the particles, as the stages hand it to an observer (the CLI writes it as VTK).

/// The particles of one snapshot, in the engine's order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleFrame {
    pub id: Vec<u64>,
    pub position: Vec<[f64; 3]>,
    pub velocity: Vec<[f64; 3]>,
    pub radius: Vec<f64>,
}
