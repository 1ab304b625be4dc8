//! The fill key: exactly the inputs the fill and settle stage depends on, so a settled placement is
//! reused only where it is the same.

use super::*;
use uq_dem::material::RollingLaw;

/// Exactly the inputs the fill and settle stage depends on: a settled placement is reused only
/// for a run whose key is equal. The lip, the gate's motion, the discharge's contact parameters
/// (unless `fill.use_run_materials`) and its time limit are not in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FillKey {
    pub code_version: String,
    pub seed: u64,
    pub particles: crate::config::Particles,
    pub stiffness: crate::config::Stiffness,
    pub pp: KeyMaterial,
    pub pw: KeyMaterial,
    pub box_length: f64,
    pub box_width: f64,
    pub wall_height: f64,
    pub fill_top: f64,
    pub fill_time_limit: f64,
    pub rest: crate::config::Rest,
    pub time: crate::config::Time,
    pub max_attempts: u64,
    /// Present only when the fill sleeps, so the keys of fills that do not (all those settled
    /// before sleeping existed among them) serialise, and digest, as they always have.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleep: Option<crate::config::Sleep>,
}

impl FillKey {
    pub fn new(s: &SceneConfig, seed: u64) -> FillKey {
        let s = &s.resolved();
        let (pp, pw) = fill_materials(s);
        FillKey {
            code_version: uq_base::CODE_VERSION.to_string(),
            seed,
            particles: s.particles.clone(),
            stiffness: s.stiffness.clone(),
            pp: KeyMaterial::new(&pp),
            pw: KeyMaterial::new(&pw),
            box_length: s.box_.length,
            box_width: s.box_.width,
            wall_height: s.box_.wall_height,
            fill_top: s.fill.top,
            fill_time_limit: s.fill.time_limit,
            rest: s.rest.clone(),
            time: s.time.clone(),
            max_attempts: s.placement.max_attempts,
            sleep: s.sleep.settings().map(|_| s.sleep),
        }
    }

    /// A hex digest of the key (sha256 of its JSON), for file names.
    pub fn digest(&self) -> String {
        use sha2::{Digest, Sha256};
        let json = serde_json::to_vec(self).expect("a key serialises");
        Sha256::digest(&json).iter().take(16).map(|b| format!("{b:02x}")).collect()
    }
}

/// A fill-stage material in a [`FillKey`]. Without rolling resistance it serialises exactly as
/// the three table-1 fields did before rolling resistance existed, so the digests (cache file
/// names) and the stored keys of placements settled by earlier versions still match.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyMaterial {
    pub restitution: f64,
    pub static_friction_deg: f64,
    pub dynamic_friction_deg: f64,
    /// `(rolling_friction, rolling_damping)`, present only when the stage resists rolling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling: Option<(f64, f64)>,
    /// The rolling law, present only when the stage resists rolling under another law than
    /// `epsd`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_law: Option<RollingLaw>,
}

impl KeyMaterial {
    pub(super) fn new(m: &Material) -> KeyMaterial {
        let rolling = (m.rolling_friction > 0.0).then_some((m.rolling_friction, m.rolling_damping));
        let rolling_law = (m.rolling_friction > 0.0 && m.rolling_law.0 != RollingLaw::Epsd).then_some(m.rolling_law.0);
        KeyMaterial {
            restitution: m.restitution,
            static_friction_deg: m.static_friction_deg,
            dynamic_friction_deg: m.dynamic_friction_deg,
            rolling,
            rolling_law,
        }
    }
}

/// The materials of the fill and settle stage.
pub(super) fn fill_materials(s: &SceneConfig) -> (Material, Material) {
    if s.fill.use_run_materials { (s.pp, s.pw) } else { (s.fill.pp, s.fill.pw) }
}
