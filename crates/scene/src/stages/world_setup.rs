//! Building the engine's world from the scene: contact parameters, time step, walls; reading the
//! box back (its walls, its particles, the energy of those inside).

use super::*;

pub(super) fn contact_params(s: &SceneConfig, m: &Material, kn: f64) -> ContactParams {
    let stiffness = if kn > 0.0 { Stiffness::Direct(kn) } else { Stiffness::YoungsModulus(s.stiffness.youngs_modulus) };
    let mut p = ContactParams::new(m.restitution, m.static_friction_deg, m.dynamic_friction_deg, stiffness)
        .with_rolling(m.rolling_friction, m.rolling_damping)
        .with_rolling_law(m.rolling_law.0);
    p.stiffness_ratio = s.stiffness.tangential_ratio;
    p
}

pub(super) fn time_step(s: &SceneConfig) -> TimeStep {
    if s.time.dt > 0.0 { TimeStep::Fixed(s.time.dt) } else { TimeStep::CollisionFraction(s.time.steps_per_collision as f64) }
}

/// The engine names a few fields by its own names; the scene's are the user's.
pub(super) fn scene_field(e: InputError) -> InputError {
    let field = match e.field.as_str() {
        "dt" => "time.dt".to_string(),
        "dt_fraction" => "time.steps_per_collision".to_string(),
        f => f.to_string(),
    };
    InputError { field, ..e }
}

pub(super) fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

pub(super) fn add_wall(world: &mut World, w: &WallShape) -> Result<WallId, InputError> {
    let [e0, e1, e2] = w.edges;
    let wall = if w.is_rectangle() {
        Wall::rectangle(v3(w.corner), v3(e0), v3(e1))
    } else {
        Wall::cuboid(v3(w.corner), v3(e0), v3(e1), v3(e2))
    }
    .map_err(|e| InputError::new(format!("wall {}", w.name), e.message))?;
    Ok(world.add_wall(wall.with_velocity(v3(w.velocity))))
}

/// The engine's walls as shapes (for pictures and snapshots).
pub fn wall_shapes(world: &World) -> Vec<WallShape> {
    world
        .walls()
        .map(|(_, w)| {
            let (c, axes, half) = (w.centre(), w.axes(), w.half_extents());
            let edge = |k: usize| [0, 1, 2].map(|i| 2.0 * half[k] * axes[k].get(i));
            let corner = [0, 1, 2].map(|i| c.get(i) - (0..3).map(|k| half[k] * axes[k].get(i)).sum::<f64>());
            let v = w.velocity();
            WallShape { name: "wall", corner, edges: [edge(0), edge(1), edge(2)], velocity: [v.x, v.y, v.z] }
        })
        .collect()
}

/// The particles of a world, for snapshots.
pub fn particle_frame(world: &World) -> ParticleFrame {
    let a = |v: &Vec3| [v.x, v.y, v.z];
    ParticleFrame {
        id: world.ids().to_vec(),
        position: world.positions().iter().map(a).collect(),
        velocity: world.velocities().iter().map(a).collect(),
        radius: world.radii().to_vec(),
    }
}

/// Particles whose centre is over the floor (or the lip): the heap, and what still flows on it.
pub(super) fn in_box(world: &World, floor_end: f64) -> impl Iterator<Item = usize> + '_ {
    world.positions().iter().enumerate().filter(move |(_, p)| p.x < floor_end).map(|(i, _)| i)
}

/// `(count, translational kinetic energy)` of the particles in the box.
pub(super) fn box_energy(world: &World, floor_end: f64) -> (usize, f64) {
    let p = world.particles();
    in_box(world, floor_end).fold((0, 0.0), |(n, e), i| (n + 1, e + 0.5 * p.mass[i] * p.velocity[i].norm2()))
}

pub(super) fn top_of(world: &World) -> f64 {
    world.positions().iter().zip(world.radii()).map(|(p, r)| p.z + r).fold(0.0, f64::max)
}
