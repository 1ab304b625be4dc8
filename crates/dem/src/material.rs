//! Contact parameters per contact type (particle-particle `pp`, particle-wall `pw`) and the
//! material-pair table built from them once per world (Yade's "physics" functor).
//!
//! The UQ layer touches exactly this place: a sampled restitution or friction angle becomes a
//! [`ContactParams`], validated up front, and [`MaterialTable::new`] turns it into the numbers the
//! contact law uses (damping ratio, `mu_s`, `mu_d`, stiffness rule, `r_K`).

use super::restitution::{DampingRelation, damping_from_restitution};
pub use super::rolling_resistance::RollingLaw;
use uq_base::InputError;
use serde::{Deserialize, Serialize};

/// How the normal stiffness `K_n` of a contact type is set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stiffness {
    /// Young's modulus `E` [Pa], by the deformability relation `K_n = pi rbar^2 E / L`
    /// (pp: `rbar = min(r_i, r_j)`, `L = r_i + r_j`; pw: `rbar = L = r_i`).
    YoungsModulus(f64),
    /// `K_n` [N/m] given directly, the same for every pair of the type.
    Direct(f64),
}

/// The inputs of one contact type, as a scene or study gives them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// Coefficient of normal restitution, in `(0, 1]`.
    pub restitution: f64,
    /// Static friction angle [deg], in `[0, 90)`; `mu_s = tan`.
    pub static_friction_deg: f64,
    /// Dynamic friction angle [deg], in `[0, static]`; `mu_d = tan`.
    pub dynamic_friction_deg: f64,
    pub stiffness: Stiffness,
    /// `r_K = K_s / K_n`, in `(0, inf)`; 2/7 makes the tangential-rotational and normal
    /// frequencies of two equal spheres equal.
    pub stiffness_ratio: f64,
    /// Restitution-damping relation; Schwager-Poeschel unless asked otherwise.
    #[serde(default)]
    pub damping_relation: DampingRelation,
    /// Coefficient of rolling resistance `mu_r`, in `[0, 1]`: the limit torque is
    /// `mu_r r_eff F_n` ([`super::rolling_resistance`]). 0 (the study's model) turns it off.
    #[serde(default)]
    pub rolling_friction: f64,
    /// Rolling damping ratio `eta_r`, in `[0, 1]`: `C_r = 2 eta_r sqrt(I_r k_r)`.
    #[serde(default)]
    pub rolling_damping: f64,
    /// Which torque the rolling limit caps ([`RollingLaw`]).
    #[serde(default)]
    pub rolling_law: RollingLaw,
}

impl ContactParams {
    /// Parameters with the default `r_K = 2/7` and the Schwager-Poeschel relation.
    pub fn new(restitution: f64, static_friction_deg: f64, dynamic_friction_deg: f64, stiffness: Stiffness) -> Self {
        ContactParams {
            restitution,
            static_friction_deg,
            dynamic_friction_deg,
            stiffness,
            stiffness_ratio: 2.0 / 7.0,
            damping_relation: DampingRelation::SchwagerPoeschel,
            rolling_friction: 0.0,
            rolling_damping: 0.0,
            rolling_law: RollingLaw::Epsd,
        }
    }

    /// The same parameters with rolling resistance `mu_r` and rolling damping ratio `eta_r`.
    pub fn with_rolling(mut self, mu_r: f64, eta_r: f64) -> Self {
        self.rolling_friction = mu_r;
        self.rolling_damping = eta_r;
        self
    }

    /// The same parameters with the rolling limit capping as `law` says.
    pub fn with_rolling_law(mut self, law: RollingLaw) -> Self {
        self.rolling_law = law;
        self
    }

    /// Checks every field; `prefix` is the contact type (`pp`, `pw`) used in the error's field name.
    pub fn validate(&self, prefix: &str) -> Result<(), InputError> {
        let field = |name: &str| format!("{prefix}.{name}");
        let e = self.restitution;
        if !(e > 0.0 && e <= 1.0) {
            return Err(InputError::new(field("restitution"), format!("{e} is outside the allowed range (0, 1]")));
        }
        for (name, v) in [("static_friction_deg", self.static_friction_deg), ("dynamic_friction_deg", self.dynamic_friction_deg)] {
            if !(0.0..90.0).contains(&v) {
                return Err(InputError::new(field(name), format!("{v} is outside the allowed range [0, 90)")));
            }
        }
        if self.dynamic_friction_deg > self.static_friction_deg {
            return Err(InputError::new(
                field("dynamic_friction_deg"),
                format!(
                    "{} is above the static friction angle {}; allowed range [0, {}]",
                    self.dynamic_friction_deg, self.static_friction_deg, self.static_friction_deg
                ),
            ));
        }
        let (name, k) = match self.stiffness {
            Stiffness::YoungsModulus(v) => ("youngs_modulus", v),
            Stiffness::Direct(v) => ("normal_stiffness", v),
        };
        if !(k > 0.0 && k.is_finite()) {
            return Err(InputError::new(field(name), format!("{k} is outside the allowed range (0, inf)")));
        }
        let r = self.stiffness_ratio;
        if !(r > 0.0 && r.is_finite()) {
            return Err(InputError::new(field("stiffness_ratio"), format!("{r} is outside the allowed range (0, inf)")));
        }
        for (name, v) in [("rolling_friction", self.rolling_friction), ("rolling_damping", self.rolling_damping)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(InputError::new(field(name), format!("{v} is outside the allowed range [0, 1]")));
            }
        }
        Ok(())
    }
}

/// The derived law constants of one contact type.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairLaw {
    pub stiffness: Stiffness,
    /// Damping ratio `eta` (from restitution).
    pub eta: f64,
    /// `r_K = K_s / K_n`.
    pub r_k: f64,
    pub mu_s: f64,
    pub mu_d: f64,
    /// Coefficient of rolling resistance `mu_r` (0: none).
    #[serde(default)]
    pub mu_r: f64,
    /// Rolling damping ratio `eta_r`.
    #[serde(default)]
    pub eta_r: f64,
    #[serde(default)]
    pub rolling_law: RollingLaw,
}

/// Stiffness and damping of one pair, computed when the pair enters the neighbour list.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairPhysics {
    /// Normal stiffness `K_n` [N/m].
    pub kn: f64,
    /// Normal damping coefficient `C_n = 2 eta sqrt(m* K_n)` [N s/m].
    pub cn: f64,
}

impl PairLaw {
    fn new(p: &ContactParams) -> PairLaw {
        PairLaw {
            stiffness: p.stiffness,
            eta: damping_from_restitution(p.restitution, p.damping_relation),
            r_k: p.stiffness_ratio,
            mu_s: p.static_friction_deg.to_radians().tan(),
            mu_d: p.dynamic_friction_deg.to_radians().tan(),
            mu_r: p.rolling_friction,
            eta_r: p.rolling_damping,
            rolling_law: p.rolling_law,
        }
    }

    /// Does this contact type resist rolling? (If not, the force loop skips every rolling term.)
    #[inline]
    pub fn rolls(&self) -> bool {
        self.mu_r > 0.0
    }

    /// Pair physics for stiffness argument `(rbar, l)` of the deformability relation and reduced mass.
    #[inline]
    fn physics(&self, rbar: f64, l: f64, m_star: f64) -> PairPhysics {
        let kn = match self.stiffness {
            Stiffness::YoungsModulus(e) => std::f64::consts::PI * rbar * rbar * e / l,
            Stiffness::Direct(k) => k,
        };
        PairPhysics { kn, cn: 2.0 * self.eta * (m_star * kn).sqrt() }
    }
}

/// The material-pair table of a world: one [`PairLaw`] per contact type.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialTable {
    pub pp: PairLaw,
    pub pw: PairLaw,
}

impl MaterialTable {
    /// Validates both parameter sets (field names `pp.*`, `pw.*`) and derives the laws.
    pub fn new(pp: &ContactParams, pw: &ContactParams) -> Result<MaterialTable, InputError> {
        pp.validate("pp")?;
        pw.validate("pw")?;
        Ok(MaterialTable { pp: PairLaw::new(pp), pw: PairLaw::new(pw) })
    }

    /// Physics of a particle-particle pair.
    #[inline]
    pub fn pp_physics(&self, ri: f64, mi: f64, rj: f64, mj: f64) -> PairPhysics {
        self.pp.physics(ri.min(rj), ri + rj, mi * mj / (mi + mj))
    }

    /// Physics of a particle-wall pair (the wall is rigid and immovable by contacts: `m* = m_i`).
    #[inline]
    pub fn pw_physics(&self, ri: f64, mi: f64) -> PairPhysics {
        self.pw.physics(ri, ri, mi)
    }
}
