//! The API example of docs/engine.md, run: a gate lifting out of a small box of spheres.

use uq_dem::{ContactParams, ParticleSpec, Stiffness, TimeStep, Vec3, Wall, World, WorldConfig};

#[test]
fn documented_example_runs() -> Result<(), Box<dyn std::error::Error>> {
    let pp = ContactParams::new(0.809, 35.5, 29.6, Stiffness::YoungsModulus(2.0e8)); // r_K = 2/7
    let pw = ContactParams::new(0.79, 27.2, 16.5, Stiffness::YoungsModulus(2.0e8));
    let mut config = WorldConfig::new(pp, pw); // gravity -9.81 z, dt = t_c/20, skin 0.2 r
    config.time_step = TimeStep::CollisionFraction(20.0);
    let spheres: Vec<_> = (0..12).map(|k| ParticleSpec::new(Vec3::new(0.185, 0.0125, 0.006 + 0.0105 * k as f64), 0.005, 1111.0)).collect();
    let mut world = World::new(config, &spheres)?;
    world.add_wall(Wall::rectangle(Vec3::ZERO, Vec3::new(0.202, 0.0, 0.0), Vec3::new(0.0, 0.025, 0.0))?);
    let gate = world.add_wall(Wall::rectangle(Vec3::new(0.2, 0.0, 0.0), Vec3::new(0.0, 0.025, 0.0), Vec3::new(0.0, 0.0, 0.32))?);
    world.step_n(2000)?;
    world.set_wall_velocity(gate, Vec3::new(0.0, 0.0, 0.5)); // moves by v dt per step
    let taken = world.run_until(400_000, |w| w.wall(gate).unwrap().centre().z > 0.5)?;
    assert!(taken < 400_000);
    // Push the column towards the open side: it rolls over the floor's edge; remove what fell.
    for slot in 0..world.len() {
        world.set_velocity(slot, Vec3::new(0.3, 0.0, 0.0));
    }
    world.step_n(80_000)?;
    let gone = world.remove_particles_where(|p| p.position.z < -0.01);
    assert!(gone > 0, "some spheres fell off the edge");
    let mut new_pp = pp;
    new_pp.restitution = 0.5;
    world.set_contact_params(new_pp, pw)?;
    let json = serde_json::to_string(&world)?;
    let back: World = serde_json::from_str(&json)?;
    assert_eq!(back.positions(), world.positions());
    assert!(world.dt() < world.dt_critical());
    println!("{}", world.counters().breakdown());
    Ok(())
}
