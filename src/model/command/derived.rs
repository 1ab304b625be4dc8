//! The placeholders every run has and the values derived by the engine's own functions
//! (friction coefficients, damping ratio, stiffness, time step), and uq's placement as a dump.

use super::*;

/// Placeholders every run has.
pub(super) const SPECIALS: [&str; 6] = ["seed", "placement_seed", "seed31", "placement_seed31", "run_id", "run_dir"];
/// Derived per contact type `pp`/`pw`.
pub(super) const CONTACT_DERIVED: [&str; 8] = ["mu_s", "mu_d", "damping_ratio", "kn", "kt", "cn", "gamma_n", "m_star"];
/// Derived from both contact types (the engine's time step).
pub(super) const GLOBAL_DERIVED: [&str; 3] = ["dt", "t_c", "dt_critical"];

pub(super) fn contact_needs(p: &str) -> Vec<String> {
    let mut v: Vec<String> = ["restitution", "static_friction_deg", "dynamic_friction_deg"].iter().map(|f| format!("{p}.{f}")).collect();
    v.extend(particle_needs().iter().map(|s| s.to_string()));
    v
}

pub(super) fn particle_needs() -> [&'static str; 2] {
    ["particles.diameter", "particles.density"]
}

/// `K_n` comes from `stiffness.kn_<p>` (when > 0) or `stiffness.youngs_modulus`.
pub(super) fn stiffness_defined(p: &str, defined: &dyn Fn(&str) -> bool) -> bool {
    defined("stiffness.youngs_modulus") || defined(&format!("stiffness.kn_{p}"))
}

/// Adds the derived values to `nums`, computed by the engine's own functions: the material
/// table (`mu = tan`, damping ratio by the chosen relation, `K_n` by the deformability relation
/// or given directly, `C_n = 2 eta sqrt(m* K_n)`) and the time step (`dt = t_c / n_c`).
pub(super) fn derive(nums: &mut BTreeMap<String, f64>, relation: DampingRelation) -> Result<(), String> {
    let get = |n: &str| nums.get(n).copied();
    let (Some(d), Some(rho)) = (get("particles.diameter"), get("particles.density")) else { return Ok(()) };
    let spec = ParticleSpec::new(Vec3::ZERO, 0.5 * d, rho);
    spec.validate(0).map_err(|e| format!("particles: {e}"))?;
    let (r, m) = (spec.radius, spec.mass());
    let mut derived = vec![("particles.radius".to_string(), r), ("particles.mass".to_string(), m)];
    let mut laws = Vec::new();
    for p in CONTACT_TYPES {
        let field = |f: &str| get(&format!("{p}.{f}"));
        let (Some(e), Some(s), Some(dy)) = (field("restitution"), field("static_friction_deg"), field("dynamic_friction_deg")) else {
            continue;
        };
        let stiffness = match (get(&format!("stiffness.kn_{p}")), get("stiffness.youngs_modulus")) {
            (Some(k), _) if k > 0.0 => Stiffness::Direct(k),
            (_, Some(y)) => Stiffness::YoungsModulus(y),
            _ => continue,
        };
        let mut params = ContactParams::new(e, s, dy, stiffness);
        params.damping_relation = relation;
        if let Some(rk) = get("stiffness.tangential_ratio") {
            params.stiffness_ratio = rk;
        }
        // The engine's own table, built for this contact type alone.
        let table = MaterialTable::new(&params, &params).map_err(|e| e.to_string().replacen("pw.", &format!("{p}."), 1).replacen("pp.", &format!("{p}."), 1))?;
        let law: PairLaw = table.pp;
        debug_assert_eq!(law.eta, damping_from_restitution(e, relation));
        let (phys, m_star) = if p == "pp" { (table.pp_physics(r, m, r, m), 0.5 * m) } else { (table.pw_physics(r, m), m) };
        derived.extend([
            (format!("{p}.mu_s"), law.mu_s),
            (format!("{p}.mu_d"), law.mu_d),
            (format!("{p}.damping_ratio"), law.eta),
            (format!("{p}.kn"), phys.kn),
            (format!("{p}.kt"), law.r_k * phys.kn),
            (format!("{p}.cn"), phys.cn),
            (format!("{p}.gamma_n"), phys.cn / m_star),
            (format!("{p}.m_star"), m_star),
        ]);
        laws.push((p, params));
    }
    if let [(_, pp), (_, pw)] = laws.as_slice() {
        let table = MaterialTable::new(pp, pw).map_err(|e| e.to_string())?;
        let particles = Particles::from_specs(&[spec]);
        let choice = match (get("time.dt"), get("time.steps_per_collision")) {
            (Some(dt), _) if dt > 0.0 => TimeStep::Fixed(dt),
            (_, Some(n)) => TimeStep::CollisionFraction(n),
            _ => TimeStep::default(),
        };
        let t = timing(choice, &table, &particles, false).map_err(|e| format!("time step: {e}"))?;
        derived.extend([("dt".to_string(), t.dt), ("t_c".to_string(), t.t_c), ("dt_critical".to_string(), t.dt_critical)]);
    }
    nums.extend(derived);
    Ok(())
}

/// The scene fields uq's initial placement is made from.
pub(super) const PLACEMENT_NEEDS: [&str; 6] =
    ["particles.count", "particles.diameter", "box.length", "box.width", "fill.top", "placement.max_attempts"];

pub(super) fn values_numbers(values: &BTreeMap<String, String>) -> BTreeMap<String, f64> {
    values.iter().filter_map(|(k, v)| v.parse().ok().map(|x| (k.clone(), x))).collect()
}

/// uq's own initial placement (the scene's fill: random sequential, seeded by the placement
/// seed) as a LAMMPS text dump (`read_dump FILE 0 x y z box no add keep`). Numbers are written
/// to round-trip exactly.
pub(super) fn placement_dump(nums: &BTreeMap<String, f64>, seed: u64) -> Result<String, String> {
    let get = |n: &str| nums.get(n).copied().ok_or(format!("the placement needs {n}"));
    let (n, r) = (get("particles.count")? as usize, 0.5 * get("particles.diameter")?);
    let hi = [get("box.length")?, get("box.width")?, get("fill.top")?];
    let centres = crate::scene::placement::random_sequential(n, r, hi, seed, get("placement.max_attempts")? as u64)
        .map_err(|e| format!("only {} of {n} particles fit below fill.top = {} m after {} random trials", e.placed, hi[2], e.attempts))?;
    let mut out = format!(
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n0 {}\n0 {}\n0 {}\nITEM: ATOMS id type x y z radius\n",
        centres.len(),
        format_number(hi[0]),
        format_number(hi[1]),
        format_number(hi[2])
    );
    for (i, c) in centres.iter().enumerate() {
        out.push_str(&format!("{} 1 {} {} {} {}\n", i + 1, format_number(c[0]), format_number(c[1]), format_number(c[2]), format_number(r)));
    }
    Ok(out)
}

/// Numbers of a scene file by dotted name (`box.length`).
pub(super) fn flatten_numbers(table: &toml::Table, prefix: &str, out: &mut BTreeMap<String, f64>) {
    for (k, v) in table {
        let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Float(x) => {
                out.insert(name, *x);
            }
            toml::Value::Integer(x) => {
                out.insert(name, *x as f64);
            }
            toml::Value::Table(t) => flatten_numbers(t, &name, out),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_values_are_the_engines() {
        let mut nums: BTreeMap<String, f64> = [
            ("particles.diameter", 0.01),
            ("particles.density", 1111.0),
            ("stiffness.youngs_modulus", 2.0e8),
            ("pp.restitution", (-std::f64::consts::FRAC_PI_2).exp()),
            ("pp.static_friction_deg", 45.0),
            ("pp.dynamic_friction_deg", 30.0),
            ("pw.restitution", 1.0),
            ("pw.static_friction_deg", 27.2),
            ("pw.dynamic_friction_deg", 16.5),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        derive(&mut nums, DampingRelation::SchwagerPoeschel).unwrap();
        // Schwager-Poeschel: e = exp(-pi/2) <-> zeta = 1/sqrt 2.
        assert!((nums["pp.damping_ratio"] - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(nums["pw.damping_ratio"], 0.0);
        assert!((nums["pp.mu_s"] - 1.0).abs() < 1e-15);
        assert!((nums["pp.mu_d"] - 30f64.to_radians().tan()).abs() < 1e-15);
        // Deformability relation: pp K_n = pi r^2 E / (2 r), pw K_n = pi r^2 E / r.
        let r = 0.005;
        assert!((nums["pp.kn"] / (std::f64::consts::PI * r * 2.0e8 / 2.0) - 1.0).abs() < 1e-14);
        assert!((nums["pw.kn"] / (std::f64::consts::PI * r * 2.0e8) - 1.0).abs() < 1e-14);
        assert!((nums["pp.kt"] / nums["pp.kn"] - 2.0 / 7.0).abs() < 1e-15);
        // LAMMPS's gamma_n = C_n / m* = 2 zeta w0.
        let m = 1111.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let w0 = (nums["pp.kn"] / (0.5 * m)).sqrt();
        assert!((nums["pp.gamma_n"] / (2.0 * 0.5f64.sqrt() * w0) - 1.0).abs() < 1e-12);
        // dt = min(t_c / 20, the dense-pile bound). Here both contact types share w0 (pw K_n is
        // twice pp's, on twice the reduced mass), so t_c / 20 = pi / (20 w0) for the undamped wall
        // contact, while twelve damped pp contacts bound the step by
        // 2 (sqrt(1 + 12 zeta^2) - sqrt(12) zeta) / (sqrt(12) w0) = 2 (sqrt 7 - sqrt 6) / (sqrt(12) w0),
        // which is smaller (0.113 / w0 against 0.157 / w0): the dense bound is the step.
        let w0_pw = (nums["pw.kn"] / m).sqrt();
        assert!((w0_pw / w0 - 1.0).abs() < 1e-12);
        let t_c_pw = std::f64::consts::PI / w0_pw;
        let dense = 2.0 * (7f64.sqrt() - 6f64.sqrt()) / (12f64.sqrt() * w0);
        assert!(dense < t_c_pw / 20.0);
        assert!((nums["dt"] / dense - 1.0).abs() < 1e-12, "dt {} against the dense bound {dense}", nums["dt"]);
    }
}
