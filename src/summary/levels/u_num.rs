//! u_num from levels studies: each folder's bias of the study's own setting against its reference,
//! the larger of |bias| and its interval's half-width, combined in quadrature (docs/summaries.md).

use super::*;

/// Resolves `[validation] u_num = { from, level }` of `spec` (the study summarized as `results`)
/// into a value: [`u_num_from`].
pub fn resolve_u_num(mut spec: ValidationSpec, results: &Results, options: &Options) -> anyhow::Result<ValidationSpec> {
    if let Some(from) = spec.u_num_from.take() {
        spec.u_num = Some(u_num_from(&from, results, options).map_err(|e| match e.downcast::<InputError>() {
            Ok(e) if e.file.is_none() => anyhow::Error::new(e.in_file(&results.study_file())),
            Ok(e) => anyhow::Error::new(e),
            Err(e) => e,
        })?);
    }
    Ok(spec)
}

/// The numerical uncertainty the levels studies `from` give the study summarized as `results`.
///
/// Each folder's part is the larger of `|bias|` of this study's setting against the folder's
/// reference level and the half-width of that bias's interval; u_num is the parts combined in
/// quadrature. Taking the half-width when it is the larger is conservative where the runs' noise
/// limits the resolution: a 95 % half-width is about two standard errors, used here as one
/// standard uncertainty, so an unresolved bias is bounded rather than read as zero.
pub fn u_num_from(from: &UnumFrom, results: &Results, options: &Options) -> anyhow::Result<Unum> {
    let mut total = 0.0;
    let mut sources = Vec::new();
    for (k, folder) in from.folders.iter().enumerate() {
        let (part, source) = u_num_part(folder, from.levels.as_ref().map(|l| &l[k]), results, options)?;
        total += part * part;
        sources.push(source);
    }
    Ok(Unum { value: total.sqrt(), source: Some(sources.join("; ")) })
}

/// One levels folder's part of u_num and a line saying where it came from.
fn u_num_part(folder: &str, level: Option<&LevelRef>, study: &Results, options: &Options) -> anyhow::Result<(f64, String)> {
    let field = "validation.u_num.from";
    let dir = Path::new(folder);
    if !dir.join("study.toml").is_file() {
        return Err(InputError::new(field, format!("{folder} is not a results folder (run `uq plan` and `uq run` for the numerics study first)")).into());
    }
    let results = Results::read(dir)?;
    let selection = Selection::of(&results);
    let validation = match results.study.get("validation") {
        Some(v) => Some(crate::summary::parse_validation(v, &results.study_file())?),
        None => None,
    };
    let mut notes = Vec::new();
    let levels = analyse(&results, &selection, validation.as_ref(), options, crate::summary::bootstrap_seed(&results), &mut notes)?;
    let Some((levels, c)) = levels.as_ref().and_then(|l| Some((l, l.convergence.as_ref()?))) else {
        return Err(InputError::new(field, format!("{folder} has no convergence analysis (a grid study with [levels.convergence])")).into());
    };
    let own;
    let wanted = match level {
        Some(l) => l,
        None => {
            let values = levels
                .inputs
                .iter()
                .map(|n| own_value(study, n).map(|v| (n.clone(), v)).ok_or_else(|| InputError::new("validation.u_num.level", format!("this study's value of {n} (the input {folder} sweeps) is not one fixed number in its plan or scene: give level = [...], one per folder"))))
                .collect::<Result<Vec<_>, _>>()?;
            own = LevelRef::Values(values);
            &own
        }
    };
    let l = find_level(&levels.inputs, &levels.levels, wanted, "validation.u_num.level")?;
    let level = &levels.levels[l];
    let bias = &level.bias;
    if level.n_ok == 0 || !bias.value.is_finite() {
        return Err(InputError::new("validation.u_num.level", format!("level {} of {folder} has no usable runs yet", levels.label(l))).into());
    }
    let half_width = if l == c.reference { 0.0 } else { 0.5 * (bias.hi - bias.lo) };
    let part = bias.value.abs().max(if half_width.is_finite() { half_width } else { 0.0 });
    let source = format!(
        "{folder}: `{}` at {} against {}: bias {} [{}, {}], part {} ({} runs)",
        levels.output,
        levels.label(l),
        levels.label(c.reference),
        crate::summary::report::num(bias.value),
        crate::summary::report::num(bias.lo),
        crate::summary::report::num(bias.hi),
        crate::summary::report::num(part),
        level.n_ok
    );
    Ok((part, source))
}

/// The study's own value of `input`: fixed in its plan, or else its scene's.
fn own_value(study: &Results, input: &str) -> Option<f64> {
    if let Some(j) = study.inputs.iter().position(|n| n == input) {
        let v = study.plan.first()?.values[j];
        return study.plan.iter().all(|r| r.values[j].to_bits() == v.to_bits()).then_some(v);
    }
    crate::scene::SceneConfig::from_file(&study.scene()?).ok()?.get(input)
}
