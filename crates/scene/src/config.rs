//! The scene file: its schema, its validation, and the shipped default scene.
//!
//! Every number of a scene is a field of [`SceneConfig`]; unknown fields are errors. Validation
//! names the field by the dotted name a user writes (`pp.restitution`, `box.lip_height`), the same
//! name `--set` and a study's inputs use (see [`super::fields`]).

use uq_base::InputError;
pub use uq_dem::material::RollingLaw;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The default scene, exactly as shipped in `studies/scenes/repose-box.toml`.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../../studies/scenes/repose-box.toml");

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    pub particles: Particles,
    pub stiffness: Stiffness,
    pub pp: Material,
    pub pw: Material,
    #[serde(rename = "box")]
    pub box_: BoxGeometry,
    pub gate: Gate,
    pub fill: Fill,
    pub discharge: Discharge,
    pub rest: Rest,
    pub time: Time,
    pub placement: Placement,
    /// Absent from a file means off (scene files before sleeping existed have no such section).
    #[serde(default)]
    pub sleep: Sleep,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particles {
    pub count: u32,
    pub diameter: f64,
    pub density: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stiffness {
    pub youngs_modulus: f64,
    pub tangential_ratio: f64,
    /// 0 derives particle-particle `K_n` from Young's modulus.
    pub kn_pp: f64,
    /// 0 derives particle-wall `K_n` from Young's modulus.
    pub kn_pw: f64,
}

/// The contact parameters of one contact type, as table 1 of the study gives them, and the
/// optional rolling resistance (not in the study's model; absent from a file means 0, off).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub restitution: f64,
    pub static_friction_deg: f64,
    pub dynamic_friction_deg: f64,
    /// Coefficient of rolling resistance `mu_r` (limit torque `mu_r r_eff F_n`), in [0, 1].
    #[serde(default)]
    pub rolling_friction: f64,
    /// Rolling damping ratio `eta_r`, in [0, 1] (acts only where `rolling_friction > 0`).
    #[serde(default)]
    pub rolling_damping: f64,
    /// What the rolling limit caps: `"epsd"` the spring (default), `"sds"` spring plus dashpot.
    /// Left out of the file when `epsd`, so scenes without it keep their form and hash.
    #[serde(default, skip_serializing_if = "LawChoice::is_default")]
    pub rolling_law: LawChoice,
}

/// A rolling law as a scene names it: `"epsd"` or `"sds"`, or, since a study's inputs are
/// numbers, 0 or 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LawChoice(pub RollingLaw);

impl LawChoice {
    fn is_default(&self) -> bool {
        self.0 == RollingLaw::Epsd
    }
}

impl Serialize for LawChoice {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0.as_str())
    }
}

impl<'de> Deserialize<'de> for LawChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        const ALLOWED: &str = "\"epsd\" (or 0: the limit caps the spring) or \"sds\" (or 1: spring plus dashpot)";
        impl serde::de::Visitor<'_> for V {
            type Value = LawChoice;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a rolling law: {ALLOWED}")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<LawChoice, E> {
                match v {
                    "epsd" => Ok(LawChoice(RollingLaw::Epsd)),
                    "sds" => Ok(LawChoice(RollingLaw::Sds)),
                    _ => Err(E::custom(format!("{v:?} is not a rolling law: {ALLOWED}"))),
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<LawChoice, E> {
                if v == 0.0 {
                    Ok(LawChoice(RollingLaw::Epsd))
                } else if v == 1.0 {
                    Ok(LawChoice(RollingLaw::Sds))
                } else {
                    Err(E::custom(format!("{v} is not a rolling law: {ALLOWED}")))
                }
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<LawChoice, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<LawChoice, E> {
                self.visit_f64(v as f64)
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxGeometry {
    pub length: f64,
    pub width: f64,
    pub wall_height: f64,
    pub lip_height: f64,
    pub lip_thickness: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gate {
    pub speed: f64,
    pub clearance: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fill {
    /// Top of the placement region; 0 sizes it from the count and the box ([`SceneConfig::resolved`]).
    pub top: f64,
    /// Above 0, the number of spheres is chosen so that the fill settles to about this multiple
    /// of `box.length` (instead of `particles.count`); absent from a file means 0, off.
    #[serde(default)]
    pub height_ratio: f64,
    pub time_limit: f64,
    pub use_run_materials: bool,
    pub pp: Material,
    pub pw: Material,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Discharge {
    pub time_limit: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rest {
    pub ke_per_particle: f64,
    pub hold: f64,
    pub check_interval: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    pub steps_per_collision: u32,
    /// 0 means `t_c / steps_per_collision`.
    pub dt: f64,
    pub gravity: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    pub max_attempts: u64,
}

/// Sleeping ([`uq_dem::sleep`]): particles that stay still are frozen until something
/// moving comes near them. A numerical setting, off by default: `speed = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sleep {
    /// m/s; a particle slower than this (and whose surface turns slower) is still; 0 is off.
    pub speed: f64,
    /// m; ... and within this distance of where its stillness began (0: no such bound).
    pub distance: f64,
    /// s a particle must stay still before it sleeps.
    pub time: f64,
    /// Steps between checks.
    pub check_steps: u64,
}

impl Default for Sleep {
    fn default() -> Self {
        Sleep { speed: 0.0, distance: 0.0, time: 0.05, check_steps: 4 }
    }
}

impl Sleep {
    /// The engine's settings, or `None` when off.
    pub fn settings(&self) -> Option<uq_dem::SleepSettings> {
        (self.speed > 0.0).then_some(uq_dem::SleepSettings { speed: self.speed, distance: self.distance, time: self.time, check_steps: self.check_steps })
    }
}

/// The solid fraction a settled fill is taken to have when `fill.height_ratio` sets the count.
/// Measured settled fills of these spheres lie between about 0.45 (a one-layer slot) and 0.55
/// (a wide box); the default box settles at 0.47.
pub const NOMINAL_SETTLED_FRACTION: f64 = 0.5;

/// The solid fraction of the box below an automatic `fill.top`. Random sequential addition jams
/// near 0.38 in bulk and near 0.55 of the area in a one-layer slot (where 0.19 of the volume is
/// 0.34 of the area at 1.2 diameters); 0.19 stays well below both, so a fill is placed in a few
/// trials a sphere whatever the box.
pub const AUTOMATIC_FILL_FRACTION: f64 = 0.19;

impl SceneConfig {
    /// The scene with its automatic values made concrete: the count from `fill.height_ratio`,
    /// `fill.top = 0` and `box.wall_height = 0` from the count and the box. Every stage runs on
    /// the resolved scene, so two scenes that resolve alike settle alike (one fill key).
    pub fn resolved(&self) -> SceneConfig {
        let mut s = self.clone();
        let (d, b) = (s.particles.diameter, &s.box_);
        let sphere = std::f64::consts::PI / 6.0 * d * d * d;
        if s.fill.height_ratio > 0.0 {
            let solid = s.fill.height_ratio * b.length * b.length * b.width * NOMINAL_SETTLED_FRACTION;
            s.particles.count = ((solid / sphere).round() as u32).max(1);
            s.fill.height_ratio = 0.0;
        }
        if s.fill.top == 0.0 {
            let solid = s.particles.count as f64 * sphere;
            s.fill.top = d + solid / (b.length * b.width * AUTOMATIC_FILL_FRACTION);
        }
        if s.box_.wall_height == 0.0 {
            s.box_.wall_height = s.fill.top + d;
        }
        s
    }

    /// The shipped default scene (`studies/scenes/repose-box.toml`).
    pub fn default_scene() -> SceneConfig {
        Self::from_toml_str(DEFAULT_SCENE_TOML).expect("the shipped default scene is valid")
    }

    /// Parses and validates a scene. Errors name the field (and the line for syntax errors).
    pub fn from_toml_str(text: &str) -> Result<SceneConfig, InputError> {
        let scene: SceneConfig = toml::from_str(text).map_err(|e| {
            let field = e.message().split('`').nth(1).unwrap_or("").to_string();
            let line = e.span().map(|s| text[..s.start].lines().count().max(1));
            let msg = e.message().trim().to_string();
            match line {
                Some(l) => InputError::new("", format!("line {l}: {msg}")),
                None => InputError::new(field, msg),
            }
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// Reads a scene file; every error is attributed to the file.
    pub fn from_file(path: &Path) -> Result<SceneConfig, InputError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new("", format!("cannot read the scene file: {e}")).in_file(path))?;
        Self::from_toml_str(&text).map_err(|e| e.in_file(path))
    }

    /// Checks every field against its allowed range; the error names the first bad field.
    /// Automatic values (0 for `fill.top`, `box.wall_height`) are checked as they resolve.
    pub fn validate(&self) -> Result<(), InputError> {
        closed("fill.height_ratio", self.fill.height_ratio, 0.0, 100.0)?;
        closed("fill.top", self.fill.top, 0.0, 100.0)?;
        closed("box.wall_height", self.box_.wall_height, 0.0, 100.0)?;
        let resolved = self.resolved();
        let p = &resolved.particles;
        let d = p.diameter;
        if self.fill.height_ratio > 0.0 && !(1..=1_000_000).contains(&p.count) {
            return Err(InputError::new(
                "fill.height_ratio",
                format!("{} gives {} spheres in this box, outside the allowed [1, 1000000]", self.fill.height_ratio, p.count),
            ));
        }
        int_range("particles.count", p.count as u64, 1, 1_000_000)?;
        open_closed("particles.diameter", d, 0.0, 1.0)?;
        open_closed("particles.density", p.density, 0.0, 1.0e5)?;

        let s = &resolved.stiffness;
        open_closed("stiffness.youngs_modulus", s.youngs_modulus, 0.0, 1.0e13)?;
        open_closed("stiffness.tangential_ratio", s.tangential_ratio, 0.0, 10.0)?;
        closed("stiffness.kn_pp", s.kn_pp, 0.0, 1.0e12)?;
        closed("stiffness.kn_pw", s.kn_pw, 0.0, 1.0e12)?;

        material("pp", &resolved.pp)?;
        material("pw", &resolved.pw)?;
        material("fill.pp", &resolved.fill.pp)?;
        material("fill.pw", &resolved.fill.pw)?;

        let b = &resolved.box_;
        open_closed("box.length", b.length, d, 100.0)?;
        closed("box.width", b.width, d, 100.0)?;
        open_closed("box.wall_height", b.wall_height, d, 100.0)?;
        closed("box.lip_height", b.lip_height, 0.0, b.wall_height)?;
        closed("box.lip_thickness", b.lip_thickness, 0.0, b.length)?;
        if b.lip_height > 0.0 && b.lip_thickness <= 0.0 {
            return Err(InputError::new(
                "box.lip_thickness",
                "must be > 0 when box.lip_height > 0 (a lip needs a top face)",
            ));
        }

        open_closed("gate.speed", resolved.gate.speed, 0.0, 1.0e3)?;
        closed("gate.clearance", resolved.gate.clearance, 0.0, b.wall_height)?;

        let f = &resolved.fill;
        if self.fill.top == 0.0 && f.top > b.wall_height {
            return Err(InputError::new(
                "fill.top",
                format!(
                    "the automatic fill.top = {:.4} m ({} spheres) is above box.wall_height = {} m; raise box.wall_height or set it to 0 (automatic)",
                    f.top, p.count, b.wall_height
                ),
            ));
        }
        closed("fill.top", f.top, d, b.wall_height)?;
        open_closed("fill.time_limit", f.time_limit, 0.0, 1.0e4)?;
        open_closed("discharge.time_limit", resolved.discharge.time_limit, 0.0, 1.0e4)?;

        let r = &resolved.rest;
        open_closed("rest.ke_per_particle", r.ke_per_particle, 0.0, 1.0)?;
        open_closed("rest.hold", r.hold, 0.0, resolved.discharge.time_limit.min(f.time_limit))?;
        open_closed("rest.check_interval", r.check_interval, 0.0, r.hold)?;

        let t = &resolved.time;
        int_range("time.steps_per_collision", t.steps_per_collision as u64, 1, 100_000)?;
        closed("time.dt", t.dt, 0.0, 1.0)?;
        closed("time.gravity", t.gravity, 0.0, 1.0e3)?;

        int_range("placement.max_attempts", resolved.placement.max_attempts, 1, i64::MAX as u64)?;

        let z = &resolved.sleep;
        closed("sleep.speed", z.speed, 0.0, 1.0e3)?;
        closed("sleep.distance", z.distance, 0.0, 1.0e3)?;
        closed("sleep.time", z.time, 0.0, 1.0e4)?;
        int_range("sleep.check_steps", z.check_steps, 1, 1_000_000)?;
        Ok(())
    }

    /// The mass of one particle.
    pub fn particle_mass(&self) -> f64 {
        let r = 0.5 * self.particles.diameter;
        self.particles.density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r
    }

    /// The x of the floor's far edge: the front of the lip, or the gate plane without a lip.
    pub fn floor_end(&self) -> f64 {
        self.box_.length + if self.box_.lip_height > 0.0 { self.box_.lip_thickness } else { 0.0 }
    }
}

fn material(prefix: &str, m: &Material) -> Result<(), InputError> {
    open_closed(&format!("{prefix}.restitution"), m.restitution, 0.0, 1.0)?;
    closed_open(&format!("{prefix}.static_friction_deg"), m.static_friction_deg, 0.0, 90.0)?;
    closed_open(&format!("{prefix}.dynamic_friction_deg"), m.dynamic_friction_deg, 0.0, 90.0)?;
    closed(&format!("{prefix}.rolling_friction"), m.rolling_friction, 0.0, 1.0)?;
    closed(&format!("{prefix}.rolling_damping"), m.rolling_damping, 0.0, 1.0)?;
    if m.dynamic_friction_deg > m.static_friction_deg {
        return Err(InputError::new(
            format!("{prefix}.dynamic_friction_deg"),
            format!(
                "{} is above {prefix}.static_friction_deg = {} (dynamic friction must not exceed static)",
                m.dynamic_friction_deg, m.static_friction_deg
            ),
        ));
    }
    Ok(())
}

fn check(field: &str, v: f64, ok: bool, range: String) -> Result<(), InputError> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(InputError::new(field, format!("{v} is outside the allowed range {range}")))
    }
}

fn open_closed(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), InputError> {
    check(field, v, v > lo && v <= hi, format!("({lo}, {hi}]"))
}

fn closed_open(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), InputError> {
    check(field, v, v >= lo && v < hi, format!("[{lo}, {hi})"))
}

fn closed(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), InputError> {
    check(field, v, v >= lo && v <= hi, format!("[{lo}, {hi}]"))
}

fn int_range(field: &str, v: u64, lo: u64, hi: u64) -> Result<(), InputError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(InputError::new(field, format!("{v} is outside the allowed range [{lo}, {hi}]")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scene_is_the_design_scene() {
        let s = SceneConfig::default_scene();
        assert_eq!(s.particles.count, 800);
        assert_eq!(s.particles.diameter, 0.010);
        assert_eq!(s.box_.lip_height, 0.002);
        assert_eq!(s.pp.restitution, 0.809);
        assert_eq!(s.pw.dynamic_friction_deg, 16.5);
        assert_eq!(s.time.steps_per_collision, 20);
        assert!((s.floor_end() - 0.202).abs() < 1e-12);
    }

    #[test]
    fn unknown_field_is_an_error_with_its_line() {
        let text = DEFAULT_SCENE_TOML.replace("lip_height = 0.002", "lip_hieght = 0.002");
        let e = SceneConfig::from_toml_str(&text).unwrap_err();
        assert!(e.to_string().contains("lip_hieght"), "{e}");
        assert!(e.to_string().contains("line "), "{e}");
    }

    #[test]
    fn out_of_range_names_field_and_range() {
        let text = DEFAULT_SCENE_TOML.replacen("restitution = 0.809", "restitution = 1.2", 1);
        let e = SceneConfig::from_toml_str(&text).unwrap_err();
        assert_eq!(e.field, "pp.restitution");
        assert!(e.message.contains("(0, 1]"), "{e}");
    }

    #[test]
    fn rolling_resistance_is_optional_off_by_default_and_validated() {
        let s = SceneConfig::default_scene();
        for m in [s.pp, s.pw, s.fill.pp, s.fill.pw] {
            assert_eq!((m.rolling_friction, m.rolling_damping), (0.0, 0.0));
        }
        let text = DEFAULT_SCENE_TOML.replacen("dynamic_friction_deg = 16.5", "dynamic_friction_deg = 16.5\nrolling_friction = 0.05\nrolling_damping = 0.3", 1);
        let r = SceneConfig::from_toml_str(&text).unwrap();
        assert_eq!((r.pw.rolling_friction, r.pw.rolling_damping, r.pp.rolling_friction), (0.05, 0.3, 0.0));
        let text = DEFAULT_SCENE_TOML.replacen("dynamic_friction_deg = 29.6", "dynamic_friction_deg = 29.6\nrolling_friction = 1.5", 1);
        let e = SceneConfig::from_toml_str(&text).unwrap_err();
        assert_eq!(e.field, "pp.rolling_friction");
        assert!(e.message.contains("[0, 1]"), "{e}");
    }

    #[test]
    fn automatic_fill_sizes_the_count_and_places_every_corner_of_a_wide_design() {
        // The corners of studies/apparatus.toml's design: 1.2-5 diameters wide, 0.15-0.30 m
        // long, a fill of 1.0-1.4 box lengths. Each must resolve to a count whose nominal settled
        // height is the ratio times the length, and place without running out of trials.
        for (width, length, ratio) in [(0.012, 0.15, 1.0), (0.012, 0.30, 1.4), (0.05, 0.15, 1.4), (0.05, 0.30, 1.4), (0.025, 0.20, 1.2)] {
            let mut s = SceneConfig::default_scene();
            s.set_many([("box.width", width), ("box.length", length), ("fill.height_ratio", ratio), ("fill.top", 0.0), ("box.wall_height", 0.0)]).unwrap();
            let r = s.resolved();
            let d = r.particles.diameter;
            let sphere = std::f64::consts::PI / 6.0 * d * d * d;
            let nominal_height = r.particles.count as f64 * sphere / (length * width * NOMINAL_SETTLED_FRACTION);
            assert!((nominal_height / length - ratio).abs() < 2.0 * sphere / (length * length * width * NOMINAL_SETTLED_FRACTION), "{width} {length} {ratio}: {nominal_height}");
            assert!(r.fill.top > nominal_height && r.box_.wall_height >= r.fill.top, "{r:?}");
            let placed = crate::placement::random_sequential(r.particles.count as usize, d / 2.0, [length, width, r.fill.top], 9, r.placement.max_attempts);
            assert_eq!(placed.map(|p| p.len()), Ok(r.particles.count as usize), "{width} {length} {ratio}");
            assert_eq!(r.resolved(), r, "resolving is idempotent");
        }
    }

    #[test]
    fn automatic_values_are_checked_as_they_resolve() {
        let mut s = SceneConfig::default_scene();
        let e = s.set_many([("fill.height_ratio", 1.2), ("fill.top", 0.0)]).unwrap_err();
        assert_eq!(e.field, "fill.top");
        assert!(e.message.contains("automatic fill.top") && e.message.contains("box.wall_height"), "{e}");
        let e = s.set_many([("fill.height_ratio", 90.0), ("box.length", 50.0)]).unwrap_err();
        assert_eq!(e.field, "fill.height_ratio");
        assert!(e.message.contains("[1, 1000000]"), "{e}");
        assert_eq!(s, SceneConfig::default_scene());
        assert_eq!(s.resolved(), s, "the default scene has nothing automatic");
    }

    #[test]
    fn integers_are_accepted_for_real_fields() {
        let text = DEFAULT_SCENE_TOML.replace("density = 1111.0", "density = 1111");
        assert_eq!(SceneConfig::from_toml_str(&text).unwrap().particles.density, 1111.0);
    }
}
