//! The comparison's analyses: per-output columns in the table-2 layout, the paired design and its
//! tests, and the placement / parameter variance split.

use super::*;

pub(super) fn strs(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The table-2 columns of `output`: the figures the folders' `[validation]` tables name (each
/// reference once, the experiment first), then uq's column of every folder.
pub(super) fn columns(members: &[Member], output: &str) -> Vec<Column> {
    let point = |v: f64| Estimate { value: v, lo: f64::NAN, hi: f64::NAN };
    let figure = |source: &'static str, f: &crate::summary::spec::Figures| Column {
        source,
        reference: f.source.clone(),
        output: output.to_string(),
        n: f.n,
        min: f.min.unwrap_or(f64::NAN),
        max: f.max.unwrap_or(f64::NAN),
        mean: point(f.mean),
        sd: point(f.sd),
    };
    let validations: Vec<_> = members.iter().filter_map(|m| m.summary.validation.as_ref().filter(|v| v.output == output)).collect();
    let mut out: Vec<Column> = Vec::new();
    let mut add = |c: Column| {
        // Figures named by one reference are the same figures (the references are built in).
        if !out.iter().any(|o| o.source == c.source && o.reference == c.reference) {
            out.push(c);
        }
    };
    for v in &validations {
        add(figure("experiment", &v.experiment));
    }
    for v in &validations {
        if let Some(s) = &v.study_simulation {
            add(figure("study", s));
        }
    }
    for m in members {
        if let Some(d) = m.summary.distribution.iter().find(|d| d.output == output) {
            out.push(Column { source: "uq", reference: m.label.clone(), output: output.to_string(), n: Some(d.n as u64), min: d.min, max: d.max, mean: d.mean, sd: d.sd });
        }
    }
    out
}

/// The runs two plans share as a paired design, as (plan index in `a`, in `b`): every `run_id`
/// in both has the same placement seed and the same value of every input both plans have (at
/// least one). `None` when the plans differ at some shared `run_id` or share fewer than two.
pub fn paired_runs(a: &Results, b: &Results) -> Option<Vec<(usize, usize)>> {
    let shared: Vec<(usize, usize)> =
        a.inputs.iter().enumerate().filter_map(|(i, n)| b.inputs.iter().position(|m| m == n).map(|j| (i, j))).collect();
    if shared.is_empty() {
        return None;
    }
    let mut pairs = Vec::new();
    for (ia, ra) in a.plan.iter().enumerate() {
        let Ok(ib) = b.plan.binary_search_by_key(&ra.run_id, |r| r.run_id) else { continue };
        let rb = &b.plan[ib];
        let same = ra.seeds.placement == rb.seeds.placement && shared.iter().all(|&(i, j)| ra.values[i].to_bits() == rb.values[j].to_bits());
        if !same {
            return None;
        }
        pairs.push((ia, ib));
    }
    (pairs.len() >= 2).then_some(pairs)
}

pub(super) fn pair_test(members: &[Member], a: usize, b: usize, output: &str, pairs: Option<&[(usize, usize)]>, cfg: &crate::stats::Bootstrap) -> PairTest {
    let value = |m: &Member| {
        let k = m.results.outputs.iter().position(|o| o == output).expect("compared outputs are every folder's");
        (values(&m.results, &m.summary.selection, k), k)
    };
    let ((xa, ka), (xb, kb)) = (value(&members[a]), value(&members[b]));
    let paired = pairs.and_then(|pairs| {
        let ok_value = |m: &Member, i: usize, k: usize| {
            m.results.finished.get(&m.results.plan[i].run_id).filter(|r| r.ok()).map(|r| r.outputs[k]).filter(|v| v.is_finite())
        };
        let d: Vec<f64> = pairs
            .iter()
            .filter_map(|&(ia, ib)| Some(ok_value(&members[b], ib, kb)? - ok_value(&members[a], ia, ka)?))
            .collect();
        if d.len() < 2 {
            return None;
        }
        let ci = bootstrap_describe(&d, &[], &crate::stats::Bootstrap { seed: cfg.seed ^ 1, ..*cfg });
        let s = describe(&d);
        Some(Paired { n: d.len(), mean: ci.mean, sd: ci.sd, min: s.min, max: s.max })
    });
    PairTest { a, b, output: output.to_string(), n_a: xa.len(), n_b: xb.len(), ks: ks_two_sample(&xa, &xb), mean_diff: mean_difference(&xa, &xb, cfg), paired }
}

/// Whether a folder's design varies its inputs from one initial placement.
pub(super) fn one_placement_parameters(m: &Member) -> bool {
    let mut seeds: Vec<u64> = m.results.plan.iter().map(|r| r.seeds.placement).collect();
    seeds.sort_unstable();
    seeds.dedup();
    m.summary.selection.design == Design::Sample && seeds.len() == 1 && !m.summary.varied_inputs.is_empty()
}

pub(super) fn splits(members: &[Member], outputs: &[String], options: &Options, seed: u64, notes: &mut Vec<String>) -> Vec<Split> {
    let placement: Vec<usize> = (0..members.len()).filter(|&i| members[i].summary.selection.design == Design::Placement).collect();
    let parameters: Vec<usize> = (0..members.len()).filter(|&i| one_placement_parameters(&members[i])).collect();
    let mut out = Vec::new();
    for &p in &placement {
        for &q in &parameters {
            for (k, output) in outputs.iter().enumerate() {
                let value = |m: &Member| {
                    let j = m.results.outputs.iter().position(|o| o == output).expect("shared");
                    values(&m.results, &m.summary.selection, j)
                };
                let cfg = options.bootstrap(crate::stats::derive_seed(seed, 2, (p * members.len() + q) as u64 * 1000 + k as u64));
                let split = two_study_split(&value(&members[p]), &value(&members[q]), &cfg);
                if split.truncated {
                    notes.push(format!("`{output}`: the parameter folder varies less than the placement folder, so the re-randomised parameter variance is set to 0"));
                }
                out.push(Split { placement: p, parameters: q, output: output.clone(), split });
            }
        }
    }
    out
}
