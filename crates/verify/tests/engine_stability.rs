//! Stability refusal, run-time guards and bad input.

use uq_dem::{ContactParams, ParticleSpec, Stiffness, TimeStep, Vec3, Wall, World, WorldConfig};
use uq_verify::stability;

fn good() -> WorldConfig {
    WorldConfig::new(uq_verify::params(0.809, 35.5, 29.6), uq_verify::params(0.79, 27.2, 16.5))
}

fn sphere() -> ParticleSpec {
    ParticleSpec::new(Vec3::new(0.0, 0.0, 0.005), 0.005, 1111.0)
}

#[test]
fn dt_above_critical_is_refused_with_the_limit() {
    let r = stability::stability_refusal();
    assert!(r.passed, "{}", r.detail);
    let mut c = good();
    c.time_step = TimeStep::Fixed(1.0);
    let e = World::new(c, &[sphere()]).unwrap_err();
    assert_eq!(e.field, "dt");
    assert!(e.message.contains("critical"), "{e}");
}

#[test]
fn forced_unstable_run_ends_unstable_with_finite_state() {
    let r = stability::forced_unstable();
    assert!(r.passed, "{}", r.detail);
}

#[test]
fn default_dt_is_collision_time_over_20() {
    let w = World::new(good(), &[sphere()]).unwrap();
    assert!((w.dt() - w.collision_time() / 20.0).abs() < 1e-20);
    assert!(w.dt() < w.dt_critical());
    // t_c by hand: pp and pw have the same w0 here (K_n/m* is equal for the two), so t_c is the
    // shorter of the two damped half periods.
    let m = sphere().mass();
    let w0 = (std::f64::consts::PI * 0.005 * 2e8 / m).sqrt();
    let eta_pw = w.materials().pw.eta;
    let eta_pp = w.materials().pp.eta;
    let t_c = (std::f64::consts::PI / (w0 * (1.0 - eta_pp * eta_pp).sqrt())).min(std::f64::consts::PI / (w0 * (1.0 - eta_pw * eta_pw).sqrt()));
    assert!(((w.collision_time() - t_c) / t_c).abs() < 1e-12);
}

fn field_of(config: WorldConfig, particles: &[ParticleSpec]) -> String {
    let e = World::new(config, particles).expect_err("must be refused");
    assert!(e.message.contains("allowed") || e.message.contains("finite"), "message names the allowed range: {e}");
    e.field
}

#[test]
fn bad_inputs_name_the_field() {
    let p = sphere();
    let mut bad = p;
    bad.radius = 0.0;
    assert_eq!(field_of(good(), &[bad]), "particles[0].radius");
    bad.radius = -1.0;
    assert_eq!(field_of(good(), &[bad]), "particles[0].radius");
    let mut bad = p;
    bad.density = 0.0;
    assert_eq!(field_of(good(), &[p, bad]), "particles[1].density");

    type Spoil = Box<dyn Fn(&mut WorldConfig)>;
    let cases: Vec<(&str, Spoil)> = vec![
        ("pp.restitution", Box::new(|c| c.pp.restitution = 0.0)),
        ("pp.restitution", Box::new(|c| c.pp.restitution = 1.2)),
        ("pw.restitution", Box::new(|c| c.pw.restitution = -0.1)),
        ("pp.static_friction_deg", Box::new(|c| c.pp.static_friction_deg = 90.0)),
        ("pw.static_friction_deg", Box::new(|c| c.pw.static_friction_deg = -1.0)),
        ("pp.dynamic_friction_deg", Box::new(|c| c.pp.dynamic_friction_deg = 40.0)),
        ("pw.dynamic_friction_deg", Box::new(|c| c.pw.dynamic_friction_deg = f64::NAN)),
        ("pp.youngs_modulus", Box::new(|c| c.pp.stiffness = Stiffness::YoungsModulus(0.0))),
        ("pw.normal_stiffness", Box::new(|c| c.pw.stiffness = Stiffness::Direct(-5.0))),
        ("pp.stiffness_ratio", Box::new(|c| c.pp.stiffness_ratio = 0.0)),
        ("skin_ratio", Box::new(|c| c.skin_ratio = 0.0)),
        ("dt", Box::new(|c| c.time_step = TimeStep::Fixed(-1e-6))),
    ];
    for (field, spoil) in cases {
        let mut c = good();
        spoil(&mut c);
        assert_eq!(field_of(c, &[p]), field, "the error must name {field}");
    }
}

#[test]
fn dynamic_friction_message_states_the_allowed_range() {
    let mut c = good();
    c.pp.dynamic_friction_deg = 36.0;
    let e = World::new(c, &[sphere()]).unwrap_err();
    assert_eq!(e.to_string(), "pp.dynamic_friction_deg: 36 is above the static friction angle 35.5; allowed range [0, 35.5]");
}

#[test]
fn degenerate_walls_are_refused() {
    let o = Vec3::ZERO;
    let x = Vec3::new(1.0, 0.0, 0.0);
    let y = Vec3::new(0.0, 1.0, 0.0);
    assert_eq!(Wall::rectangle(o, Vec3::ZERO, y).unwrap_err().field, "wall.edge1");
    assert_eq!(Wall::rectangle(o, x, x * 2.0).unwrap_err().field, "wall.edge2");
    assert_eq!(Wall::rectangle(o, x, Vec3::new(1.0, 1.0, 0.0)).unwrap_err().field, "wall.edge2");
    assert_eq!(Wall::rectangle(Vec3::new(f64::NAN, 0.0, 0.0), x, y).unwrap_err().field, "wall.origin");
    assert_eq!(Wall::plane(o, Vec3::ZERO).unwrap_err().field, "wall.normal");
    assert_eq!(Wall::cuboid(o, x, y, Vec3::ZERO).unwrap_err().field, "wall.edge3");
    assert!(Wall::rectangle(o, x, y).is_ok());
}

#[test]
fn adding_a_smaller_particle_that_breaks_dt_is_refused() {
    let mut c = good();
    let w0 = World::new(good(), &[sphere()]).unwrap();
    c.time_step = TimeStep::Fixed(0.9 * w0.dt_stable());
    let mut w = World::new(c, &[sphere()]).unwrap();
    let tiny = ParticleSpec::new(Vec3::new(1.0, 0.0, 0.0), 0.0005, 1111.0);
    let e = w.add_particles(&[tiny]).unwrap_err();
    assert_eq!(e.field, "particles");
    assert_eq!(w.len(), 1, "nothing added on error");
    ContactParams::new(0.5, 10.0, 5.0, Stiffness::Direct(1e5)).validate("pp").unwrap();
}
