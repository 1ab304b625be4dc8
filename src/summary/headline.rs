//! The headline numbers as one JSON object (`uq summarize --json`, and `summary/summary.json`).
//! Keys are sorted (serde_json's map), floats are printed shortest-exact, missing numbers are
//! `null`: the same summary gives the same bytes.

use super::tables::conf;
use super::{Estimate, Summary};
use serde_json::{Map, Value, json};

fn est(name: &str, e: &Estimate, into: &mut Map<String, Value>) {
    into.insert(name.to_string(), json!(e.value));
    into.insert(format!("{name}_lo"), json!(e.lo));
    into.insert(format!("{name}_hi"), json!(e.hi));
}

pub fn headline(s: &Summary) -> Value {
    let sel = &s.selection;
    let mut distribution = Map::new();
    for d in &s.distribution {
        let mut m = Map::new();
        m.insert("n".into(), json!(d.n));
        m.insert("min".into(), json!(d.min));
        m.insert("max".into(), json!(d.max));
        est("mean", &d.mean, &mut m);
        est("sd", &d.sd, &mut m);
        let q: Map<String, Value> =
            super::tables::QUANTILES.iter().zip(&d.quantiles).map(|((_, name), v)| (name.to_string(), json!(v))).collect();
        m.insert("quantiles".into(), Value::Object(q));
        distribution.insert(d.output.clone(), Value::Object(m));
    }
    let validation = s.validation.as_ref().map(|v| {
        let mut m = Map::new();
        m.insert("output".into(), json!(v.output));
        m.insert("experiment".into(), json!(v.experiment.source));
        m.insert("assumption".into(), json!(v.assumption));
        m.insert("n".into(), json!(v.n));
        m.insert("S".into(), json!(v.s));
        m.insert("D".into(), json!(v.d));
        m.insert("E".into(), json!(v.e));
        est("mean_diff_sd", &v.mean_diff_sd, &mut m);
        est("variance_ratio", &v.variance_ratio, &mut m);
        est("area_metric", &v.area_metric, &mut m);
        m.insert("u_num".into(), json!(v.u_num.as_ref().map(|u| u.value)));
        m.insert("u_num_source".into(), json!(v.u_num.as_ref().and_then(|u| u.source.clone())));
        m.insert("u_num_missing".into(), json!(v.u_num.is_none()));
        m.insert("u_input".into(), json!(v.u_input));
        m.insert("u_D".into(), json!(v.u_d));
        m.insert("u_val".into(), json!(v.u_val));
        Value::Object(m)
    });
    let sensitivity: Vec<Value> = s
        .sensitivity
        .iter()
        .map(|c| {
            let mut m = Map::new();
            m.insert("output".into(), json!(c.output));
            m.insert("input".into(), json!(c.input));
            est("spearman", &c.spearman, &mut m);
            est("prcc", &c.prcc, &mut m);
            est("src", &c.src, &mut m);
            est("src_r2", &c.r2, &mut m);
            Value::Object(m)
        })
        .collect();
    let sobol: Vec<Value> = s
        .sobol
        .iter()
        .map(|r| {
            json!({
                "input": r.input, "output": r.output, "N": r.n,
                "S1": r.s1.value, "S1_lo": r.s1.lo, "S1_hi": r.s1.hi, "S1_conf": conf(&r.s1),
                "ST": r.st.value, "ST_lo": r.st.lo, "ST_hi": r.st.hi, "ST_conf": conf(&r.st),
            })
        })
        .collect();
    let variance: Vec<Value> = s
        .variance_split
        .iter()
        .map(|v| {
            let mut m = Map::new();
            m.insert("output".into(), json!(v.output));
            m.insert("n_samples".into(), json!(v.n_samples));
            m.insert("n_runs".into(), json!(v.n_runs));
            est("var_placement", &v.placement, &mut m);
            est("var_parameters", &v.parameters, &mut m);
            est("var_interaction", &v.interaction, &mut m);
            est("frac_parameters", &v.parameter_fraction, &mut m);
            m.insert("method".into(), json!(v.method));
            m.insert("truncated".into(), json!(v.truncated));
            Value::Object(m)
        })
        .collect();
    json!({
        "study": s.study,
        "design": sel.design.name(),
        "n_runs": sel.n_planned,
        "n_done": sel.n_done,
        "n_ok": sel.n_ok,
        "n_failed": sel.n_failed,
        "n_pending": sel.n_pending,
        "n_used": sel.n_used,
        "n_dropped": sel.n_dropped,
        "failed_by_status": sel.failed_by_status,
        "drop_rule": sel.rule,
        "bootstrap": { "resamples": s.options.bootstrap, "confidence": s.options.confidence, "seed": s.seed },
        "outputs": s.outputs,
        "varied_inputs": s.varied_inputs,
        "distribution": distribution,
        "validation": validation,
        "sensitivity": sensitivity,
        "sobol": sobol,
        "variance_split": variance,
        "pbox": super::pbox::headline(&s.pbox),
        "levels": super::levels::report::headline(s),
        "surrogate": super::surrogate::report::headline(s),
        "surrogate_requested": s.options.surrogate == super::surrogate::Mode::Always,
        "notes": s.notes,
    })
}
