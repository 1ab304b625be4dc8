//! Sensitivity of each analysed output to each varied input: rank and linear measures from any
//! design (Spearman, PRCC, SRC with the regression's R^2), Sobol indices from a Saltelli design,
//! and for a nested design the split of the variance between placement and parameters. Every
//! measure carries a bootstrap interval.

use crate::results::Results;
use super::selection::{Design, Selection};
use super::{Estimate, Options};
use crate::stats;

/// What every estimator here reads.
pub struct Inputs<'a> {
    pub results: &'a Results,
    pub selection: &'a Selection,
    pub outputs: &'a [String],
    /// The varied inputs, in plan column order.
    pub inputs: &'a [String],
    pub options: &'a Options,
    pub seed: u64,
}

impl Inputs<'_> {
    fn output_index(&self, name: &str) -> usize {
        self.results.outputs.iter().position(|o| o == name).expect("analysed outputs are outputs")
    }

    fn input_index(&self, name: &str) -> usize {
        self.results.inputs.iter().position(|o| o == name).expect("varied inputs are inputs")
    }

    /// A seed of its own for each (analysis, output), so adding an output moves no other interval.
    fn seed(&self, analysis: u64, output: usize) -> u64 {
        stats::derive_seed(self.seed, analysis, output as u64)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Correlations {
    pub output: String,
    pub input: String,
    pub spearman: Estimate,
    pub prcc: Estimate,
    pub src: Estimate,
    /// R^2 of the linear regression behind the SRCs (the same for every input of an output).
    pub r2: Estimate,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SobolRow {
    pub output: String,
    pub input: String,
    /// First-order index (Saltelli 2010).
    pub s1: Estimate,
    /// Total index (Jansen 1999).
    pub st: Estimate,
    /// Base samples used (complete Saltelli samples).
    pub n: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct VarianceSplit {
    pub output: String,
    /// Parameter samples with at least two ok placements, and runs in them.
    pub n_samples: usize,
    pub n_runs: usize,
    /// Within a parameter sample: the initial placement's variance (MSW).
    pub placement: Estimate,
    /// Between parameter samples: `max(0, (MSB - MSW) / n0)`.
    pub parameters: Estimate,
    /// `parameters / (parameters + placement)`.
    pub parameter_fraction: Estimate,
    /// The parameter x placement interaction of a crossed design (NaN for a nested one).
    pub interaction: Estimate,
    /// Whether a component's estimate was negative and set to 0.
    pub truncated: bool,
    /// `nested` (one-way ANOVA) or `crossed` (two-way ANOVA).
    pub method: &'static str,
}

/// Spearman, PRCC and SRC of every (output, varied input), from the selection's rows (for a
/// Saltelli design its `A` and `B` rows, which are independent draws).
pub fn correlations(e: &Inputs, notes: &mut Vec<String>) -> Vec<Correlations> {
    if e.inputs.is_empty() {
        notes.push("no input varies over the runs used: no sensitivity measures".into());
        return Vec::new();
    }
    let mut out = Vec::new();
    for name in e.outputs {
        let k = e.output_index(name);
        // Rows where the output is finite; inputs as columns.
        let rows: Vec<usize> = e
            .selection
            .rows
            .iter()
            .copied()
            .filter(|&i| e.results.finished.get(&e.results.plan[i].run_id).is_some_and(|r| r.outputs[k].is_finite()))
            .collect();
        if rows.len() < e.inputs.len() + 3 {
            notes.push(format!("`{name}`: {} rows are too few for {} inputs' correlation measures", rows.len(), e.inputs.len()));
            continue;
        }
        let y: Vec<f64> = rows.iter().map(|&i| e.results.finished[&e.results.plan[i].run_id].outputs[k]).collect();
        let x: Vec<Vec<f64>> = e
            .inputs
            .iter()
            .map(|n| {
                let j = e.input_index(n);
                rows.iter().map(|&i| e.results.plan[i].values[j]).collect()
            })
            .collect();
        if !varies(&y) {
            notes.push(format!("`{name}` takes one value over the runs: no sensitivity measures"));
            continue;
        }
        if rows.len() < 10 * e.inputs.len() {
            notes.push(format!(
                "`{name}`: {} runs for {} inputs: correlation measures and their intervals are rough (a rule of thumb asks for 10 runs per input)",
                rows.len(),
                e.inputs.len()
            ));
        }
        let columns: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
        let m = stats::correlation_sensitivity(&columns, &y, &e.options.bootstrap(e.seed(super::CORRELATION_STREAM, k)));
        for (j, input) in e.inputs.iter().enumerate() {
            out.push(Correlations {
                output: name.clone(),
                input: input.clone(),
                spearman: m.spearman[j],
                prcc: m.prcc[j],
                src: m.src[j],
                r2: m.r2,
            });
        }
    }
    out
}

/// Sobol S1 and ST of every (output, input) of a Saltelli design, from its complete samples.
pub fn sobol(e: &Inputs, notes: &mut Vec<String>) -> Vec<SobolRow> {
    let Design::Saltelli { inputs } = &e.selection.design else { return Vec::new() };
    let samples = &e.selection.saltelli;
    let mut out = Vec::new();
    for name in e.outputs {
        let k = e.output_index(name);
        let y = |i: usize| e.results.finished[&e.results.plan[i].run_id].outputs[k];
        // An ok run without a value for this output would break the pairing: use whole samples.
        let usable: Vec<_> = samples.iter().filter(|s| y(s.a).is_finite() && y(s.b).is_finite() && s.ab.iter().all(|&i| y(i).is_finite())).collect();
        if usable.len() < samples.len() {
            notes.push(format!("`{name}`: {} Saltelli samples without a finite value dropped whole", samples.len() - usable.len()));
        }
        if usable.len() < 2 {
            notes.push(format!("`{name}`: {} complete Saltelli samples are too few for Sobol indices", usable.len()));
            continue;
        }
        let ya: Vec<f64> = usable.iter().map(|s| y(s.a)).collect();
        let yb: Vec<f64> = usable.iter().map(|s| y(s.b)).collect();
        if !varies(&ya) && !varies(&yb) && ya.first() == yb.first() {
            notes.push(format!("`{name}` takes one value over the runs: no Sobol indices"));
            continue;
        }
        let yab: Vec<Vec<f64>> = usable.iter().map(|s| s.ab.iter().map(|&i| y(i)).collect()).collect();
        let outputs = stats::SaltelliOutputs::new(ya, yb, yab);
        let idx = stats::sobol_bootstrap(&outputs, &e.options.bootstrap(e.seed(super::SOBOL_STREAM, k)));
        for (j, input) in inputs.iter().enumerate() {
            out.push(SobolRow { output: name.clone(), input: input.clone(), s1: idx[j].s1, st: idx[j].st, n: usable.len() });
        }
    }
    out
}

/// For a design with placement replicates of several parameter samples: the split of the
/// variance between placement and parameters — one-way ANOVA when each sample has placements of
/// its own (nested), two-way when the samples share them (crossed).
pub fn variance_split(e: &Inputs, notes: &mut Vec<String>) -> Vec<VarianceSplit> {
    match e.selection.design {
        Design::Nested => nested_split(e, notes),
        Design::Crossed => crossed_split(e, notes),
        _ => Vec::new(),
    }
}

/// The finite values of output `k` over the selection's rows with their plan indices.
fn finite_rows(e: &Inputs, k: usize) -> Vec<(usize, f64)> {
    e.selection
        .rows
        .iter()
        .map(|&i| (i, e.results.finished[&e.results.plan[i].run_id].outputs[k]))
        .filter(|(_, v)| v.is_finite())
        .collect()
}

fn crossed_split(e: &Inputs, notes: &mut Vec<String>) -> Vec<VarianceSplit> {
    let mut out = Vec::new();
    for name in e.outputs {
        let k = e.output_index(name);
        let rows = finite_rows(e, k);
        let y: Vec<f64> = rows.iter().map(|r| r.1).collect();
        if !varies(&y) {
            notes.push(format!("`{name}` takes one value over the runs: no variance split"));
            continue;
        }
        let param: Vec<usize> = rows.iter().map(|r| e.results.plan[r.0].sample as usize).collect();
        // Placements are told apart by their seed: the same seed is the same initial packing.
        let mut seeds: Vec<u64> = rows.iter().map(|r| e.results.plan[r.0].seeds.placement).collect();
        seeds.sort_unstable();
        seeds.dedup();
        let placement: Vec<usize> =
            rows.iter().map(|r| seeds.binary_search(&e.results.plan[r.0].seeds.placement).expect("listed")).collect();
        let v = stats::variance_split::variance_split_crossed_bootstrap(&param, &placement, &y, &e.options.bootstrap(e.seed(super::VARIANCE_STREAM, k)));
        if v.split.params < 2 || v.split.placements < 2 {
            notes.push(format!("`{name}`: fewer than 2 parameter samples with every placement ok: no variance split"));
            continue;
        }
        if v.split.dropped > 0 {
            notes.push(format!("`{name}`: {} parameter samples missing a placement dropped whole from the variance split", v.split.dropped));
        }
        if v.split.truncated {
            notes.push(format!("`{name}`: a negative variance component of the crossed split is set to 0"));
        }
        out.push(VarianceSplit {
            output: name.clone(),
            n_samples: v.split.params,
            n_runs: v.split.params * v.split.placements,
            placement: v.placement_var,
            parameters: v.parameter_var,
            parameter_fraction: v.parameter_fraction,
            interaction: v.interaction_var,
            truncated: v.split.truncated,
            method: "crossed",
        });
    }
    out
}

fn nested_split(e: &Inputs, notes: &mut Vec<String>) -> Vec<VarianceSplit> {
    let mut out = Vec::new();
    for name in e.outputs {
        let k = e.output_index(name);
        // Runs by parameter sample, in run order; a sample needs two ok placements to say
        // anything about the placement's variance.
        let rows = finite_rows(e, k);
        let group: Vec<usize> = rows.iter().map(|r| e.results.plan[r.0].sample as usize).collect();
        let y: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let mut sizes: std::collections::BTreeMap<usize, usize> = Default::default();
        for g in &group {
            *sizes.entry(*g).or_default() += 1;
        }
        let keep: Vec<bool> = group.iter().map(|g| sizes[g] >= 2).collect();
        let group: Vec<usize> = group.iter().zip(&keep).filter(|(_, k)| **k).map(|(g, _)| *g).collect();
        let y: Vec<f64> = y.iter().zip(&keep).filter(|(_, k)| **k).map(|(v, _)| *v).collect();
        let n_samples = sizes.values().filter(|&&n| n >= 2).count();
        if !varies(&y) {
            notes.push(format!("`{name}` takes one value over the runs: no variance split"));
            continue;
        }
        if n_samples < 2 {
            notes.push(format!("`{name}`: fewer than 2 parameter samples with 2 ok placements: no variance split"));
            continue;
        }
        let v = stats::variance_split_bootstrap(&group, &y, &e.options.bootstrap(e.seed(super::VARIANCE_STREAM, k)));
        if v.split.truncated {
            notes.push(format!("`{name}`: the parameters' variance estimate was negative and is set to 0 (no parameter effect beyond placement noise)"));
        }
        out.push(VarianceSplit {
            output: name.clone(),
            n_samples,
            n_runs: y.len(),
            placement: v.placement_var,
            parameters: v.parameter_var,
            parameter_fraction: v.parameter_fraction,
            interaction: Estimate { value: f64::NAN, lo: f64::NAN, hi: f64::NAN },
            truncated: v.split.truncated,
            method: "nested",
        });
    }
    out
}

/// Whether `x` holds two different values.
pub fn varies(x: &[f64]) -> bool {
    x.iter().any(|v| v.to_bits() != x[0].to_bits())
}
