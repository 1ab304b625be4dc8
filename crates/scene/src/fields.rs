//! Setting any scene field by its dotted name (`pp.restitution`, `box.lip_height`).
//!
//! One mechanism serves `uq sim --set` and a study's inputs: the scene is turned into its TOML
//! tree, the leaf is replaced (keeping the leaf's type: real, integer or boolean), and the tree is
//! read back and validated exactly as a scene file is. The names are therefore the scene file's
//! own, and nothing can be set that a file could not say.

use super::config::SceneConfig;
use uq_base::{InputError, nearest};
use toml::Value;

/// Every settable field's dotted name, in a stable (sorted) order.
pub fn settable_names() -> Vec<String> {
    let mut names = Vec::new();
    collect_leaves(&tree(&SceneConfig::default_scene()), "", &mut names);
    names.sort();
    names
}

impl SceneConfig {
    /// A field's value by its dotted name, as the stages see it (automatic values resolved);
    /// booleans as 0 or 1. `None` for a name that is not a field.
    pub fn get(&self, name: &str) -> Option<f64> {
        let mut root = tree(&self.resolved());
        let leaf = leaf_mut(&mut root, name)?;
        match &*leaf {
            Value::Float(x) => Some(*x),
            Value::Integer(i) => Some(*i as f64),
            Value::Boolean(b) => Some(f64::from(u8::from(*b))),
            Value::String(s) => choices_of(leaf)?.iter().position(|c| c == s).map(|i| i as f64),
            _ => None,
        }
    }

    /// Sets a field from a number (a study's input). Integer fields need an integral value,
    /// booleans 0 or 1.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), InputError> {
        self.set_many([(name, value)])
    }

    /// Sets several fields from numbers and validates the result once, as a whole: a run that
    /// lowers a static friction angle together with its dynamic one is judged by both new values,
    /// never by one new value against the other's old one.
    pub fn set_many<'a>(&mut self, values: impl IntoIterator<Item = (&'a str, f64)>) -> Result<(), InputError> {
        self.edit(values, number_leaf)
    }

    /// Sets a field from text (`uq sim --set name=text`): a number, or `true`/`false`.
    pub fn set_str(&mut self, name: &str, text: &str) -> Result<(), InputError> {
        self.edit([(name, text)], text_leaf)
    }

    /// Applies `name=value` assignments (the `--set` form), validated together like [`Self::set_many`].
    pub fn apply_assignments<'a>(&mut self, sets: impl IntoIterator<Item = &'a str>) -> Result<(), InputError> {
        let pairs = sets
            .into_iter()
            .map(|s| {
                s.split_once('=')
                    .map(|(name, value)| (name.trim(), value))
                    .ok_or_else(|| InputError::new(s.trim(), "expected name=value, e.g. pp.restitution=0.8"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        self.edit(pairs, text_leaf)
    }

    /// Replaces each named leaf of the scene's TOML tree, then reads the tree back and validates
    /// it exactly as a scene file is. Nothing changes unless all of it is valid.
    fn edit<'a, T>(
        &mut self,
        items: impl IntoIterator<Item = (&'a str, T)>,
        convert: fn(&Value, T) -> Result<Value, String>,
    ) -> Result<(), InputError> {
        let mut root = tree(self);
        let mut last = "";
        for (name, v) in items {
            let leaf = leaf_mut(&mut root, name).ok_or_else(|| unknown(name))?;
            *leaf = convert(leaf, v).map_err(|m| InputError::new(name, m))?;
            last = name;
        }
        let scene: SceneConfig = root.try_into().map_err(|e: toml::de::Error| InputError::new(last, e.message()))?;
        scene.validate()?;
        *self = scene;
        Ok(())
    }
}

/// Fields that name one of a closed set of choices. A study's inputs are numbers, so each choice
/// is also its index in the list (the rolling law: 0 is `"epsd"`, 1 is `"sds"`).
const CHOICES: &[(&str, &[&str])] = &[("rolling_law", &["epsd", "sds"])];

/// The choices of a field named by its last part (`rolling_law`), in index order; `None` for a
/// field that is not a choice.
pub fn choices(leaf: &str) -> Option<&'static [&'static str]> {
    CHOICES.iter().find(|(name, _)| *name == leaf).map(|(_, c)| *c)
}

fn choices_of(old: &Value) -> Option<&'static [&'static str]> {
    let Value::String(s) = old else { return None };
    CHOICES.iter().map(|(_, c)| *c).find(|c| c.contains(&s.as_str()))
}

fn choice_leaf(choices: &[&str], index: f64) -> Result<Value, String> {
    let allowed = || choices.iter().enumerate().map(|(i, c)| format!("{i} ({c})")).collect::<Vec<_>>().join(", ");
    (index.fract() == 0.0 && index >= 0.0 && (index as usize) < choices.len())
        .then(|| Value::String(choices[index as usize].to_string()))
        .ok_or_else(|| format!("{index} is not one of the choices {}", allowed()))
}

fn number_leaf(old: &Value, value: f64) -> Result<Value, String> {
    if let Some(choices) = choices_of(old) {
        return choice_leaf(choices, value);
    }
    match old {
        Value::Float(_) => Ok(Value::Float(value)),
        Value::Integer(_) if value.fract() == 0.0 && value >= 0.0 && value <= i64::MAX as f64 => Ok(Value::Integer(value as i64)),
        Value::Integer(_) => Err(format!("{value} is not a non-negative integer")),
        Value::Boolean(_) if value == 0.0 || value == 1.0 => Ok(Value::Boolean(value == 1.0)),
        Value::Boolean(_) => Err(format!("{value} is not a boolean (0 or 1)")),
        _ => Err("is not a number field".to_string()),
    }
}

fn text_leaf(old: &Value, text: &str) -> Result<Value, String> {
    let text = text.trim();
    if let Some(choices) = choices_of(old) {
        if choices.contains(&text) {
            return Ok(Value::String(text.to_string()));
        }
        return text.parse::<f64>().map_err(|_| format!("`{text}` is not one of {choices:?}")).and_then(|i| choice_leaf(choices, i));
    }
    match old {
        Value::Float(_) => text.parse::<f64>().map(Value::Float).map_err(|_| format!("`{text}` is not a number")),
        Value::Integer(_) => text
            .parse::<i64>()
            .ok()
            .filter(|v| *v >= 0)
            .map(Value::Integer)
            .ok_or_else(|| format!("`{text}` is not a non-negative integer")),
        Value::Boolean(_) => text.parse::<bool>().map(Value::Boolean).map_err(|_| format!("`{text}` is not true or false")),
        _ => Err("is not a settable field".to_string()),
    }
}

fn unknown(name: &str) -> InputError {
    let names = settable_names();
    let hint = match nearest(name, names.iter().map(String::as_str)) {
        Some(n) => format!("unknown scene field; did you mean `{n}`?"),
        None => "unknown scene field (see docs/scene.md for the fields)".to_string(),
    };
    InputError::new(name, hint)
}

/// The scene as its TOML tree, with every choice field present: a file may leave a choice at its
/// default unsaid, but a study must still be able to set it.
fn tree(scene: &SceneConfig) -> Value {
    let mut root = Value::try_from(scene).expect("a scene serialises to TOML");
    fill_choices(&mut root);
    root
}

/// A table that holds a rolling friction is a material, and a material has a rolling law.
fn fill_choices(v: &mut Value) {
    let Value::Table(t) = v else { return };
    if t.contains_key("rolling_friction") {
        for (name, choices) in CHOICES {
            t.entry(name.to_string()).or_insert_with(|| Value::String(choices[0].to_string()));
        }
    }
    for (_, child) in t.iter_mut() {
        fill_choices(child);
    }
}

fn leaf_mut<'a>(root: &'a mut Value, name: &str) -> Option<&'a mut Value> {
    let mut v = root;
    for part in name.split('.') {
        v = v.as_table_mut()?.get_mut(part)?;
    }
    (!v.is_table()).then_some(v)
}

fn collect_leaves(v: &Value, prefix: &str, out: &mut Vec<String>) {
    match v {
        Value::Table(t) => {
            for (k, child) in t {
                let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                collect_leaves(child, &name, out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_files_dotted_names() {
        let names = settable_names();
        for n in ["pp.restitution", "pw.static_friction_deg", "box.lip_height", "fill.pp.restitution", "particles.count", "pp.rolling_friction", "pw.rolling_damping"] {
            assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
        }
        assert!(!names.iter().any(|x| x == "pp"), "tables are not leaves");
        assert!(names.iter().any(|x| x == "pw.rolling_law"), "a choice left at its default is still settable");
    }

    #[test]
    fn a_choice_is_set_by_its_name_or_its_index() {
        use crate::config::RollingLaw;
        let mut s = SceneConfig::default_scene();
        assert_eq!(s.get("pp.rolling_law"), Some(0.0));
        s.set("pp.rolling_law", 1.0).unwrap();
        assert_eq!(s.pp.rolling_law.0, RollingLaw::Sds);
        assert_eq!(s.get("pp.rolling_law"), Some(1.0));
        assert_eq!(s.pw.rolling_law.0, RollingLaw::Epsd, "one field only");
        s.set_str("pp.rolling_law", "epsd").unwrap();
        assert_eq!(s.pp.rolling_law.0, RollingLaw::Epsd);
        s.set_str("pw.rolling_law", "1").unwrap();
        assert_eq!(s.pw.rolling_law.0, RollingLaw::Sds);
        let err = s.clone().set("pp.rolling_law", 2.0).unwrap_err().to_string();
        assert!(err.contains("pp.rolling_law") && err.contains("0 (epsd), 1 (sds)"), "{err}");
        assert!(s.clone().set_str("pp.rolling_law", "cdt").is_err());
    }

    #[test]
    fn set_changes_exactly_one_field() {
        let base = SceneConfig::default_scene();
        let mut s = base.clone();
        s.set("box.lip_height", 0.001).unwrap();
        assert_eq!(s.box_.lip_height, 0.001);
        s.box_.lip_height = base.box_.lip_height;
        assert_eq!(s, base);
        s.set_str("particles.count", "200").unwrap();
        assert_eq!(s.particles.count, 200);
        s.set("fill.use_run_materials", 1.0).unwrap();
        assert!(s.fill.use_run_materials);
    }

    #[test]
    fn get_reads_what_set_wrote_and_resolves_automatic_values() {
        let mut s = SceneConfig::default_scene();
        assert_eq!(s.get("time.steps_per_collision"), Some(20.0));
        assert_eq!(s.get("stiffness.youngs_modulus"), Some(2.0e8));
        assert_eq!(s.get("fill.use_run_materials"), Some(0.0));
        assert_eq!(s.get("pp"), None, "a table is not a field");
        assert_eq!(s.get("pp.restitucion"), None);
        s.set_many([("fill.height_ratio", 1.2), ("fill.top", 0.0), ("box.wall_height", 0.0)]).unwrap();
        assert_eq!(s.get("particles.count"), Some(s.resolved().particles.count as f64));
        assert!(s.get("fill.top").unwrap() > 0.3);
    }

    #[test]
    fn a_joint_change_is_judged_as_a_whole() {
        // Both angles below the file's dynamic 16.5 deg: set one at a time, the first would leave
        // static < dynamic; together they are a valid contact.
        let mut s = SceneConfig::default_scene();
        assert!(s.clone().set("pw.static_friction_deg", 10.0).is_err());
        s.set_many([("pw.static_friction_deg", 10.0), ("pw.dynamic_friction_deg", 5.0)]).unwrap();
        assert_eq!((s.pw.static_friction_deg, s.pw.dynamic_friction_deg), (10.0, 5.0));
        let mut t = SceneConfig::default_scene();
        t.apply_assignments(["pw.static_friction_deg=10", "pw.dynamic_friction_deg=5"]).unwrap();
        assert_eq!(s, t);
        // and a joint change that is invalid changes nothing
        let base = SceneConfig::default_scene();
        let mut u = base.clone();
        assert!(u.set_many([("pw.static_friction_deg", 10.0), ("pw.dynamic_friction_deg", 12.0)]).is_err());
        assert_eq!(u, base);
    }

    #[test]
    fn set_validates_like_a_file() {
        let mut s = SceneConfig::default_scene();
        let e = s.set("pp.restitution", 1.5).unwrap_err();
        assert_eq!(e.field, "pp.restitution");
        assert!(e.message.contains("(0, 1]"));
        let e = s.set("pp.dynamic_friction_deg", 40.0).unwrap_err();
        assert_eq!(e.field, "pp.dynamic_friction_deg");
        let e = s.set("pw.rolling_friction", -0.1).unwrap_err();
        assert_eq!(e.field, "pw.rolling_friction");
        assert!(e.message.contains("[0, 1]"), "{e}");
        let e = s.set("particles.count", 10.5).unwrap_err();
        assert_eq!(e.field, "particles.count");
        assert_eq!(s, SceneConfig::default_scene(), "a refused set leaves the scene as it was");
    }

    #[test]
    fn unknown_names_get_a_suggestion() {
        let mut s = SceneConfig::default_scene();
        let e = s.set("pp.restitucion", 0.5).unwrap_err();
        assert!(e.message.contains("pp.restitution"), "{e}");
        let e = s.apply_assignments(["box.lip_heigth=0.001"]).unwrap_err();
        assert!(e.message.contains("box.lip_height"), "{e}");
        assert!(s.apply_assignments(["box.lip_height"]).is_err());
    }
}
