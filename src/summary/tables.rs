//! The summary's tables as Parquet: one file per table, every table always written (empty when
//! its analysis does not apply), so scripts can rely on the layout. Missing numbers are nulls.

use super::{Estimate, Summary};
use anyhow::Result;
use polars::prelude::{Column, DataFrame};

/// Quantile levels of the distribution table, and their column names.
pub const QUANTILES: [(f64, &str); 5] = [(0.05, "q05"), (0.25, "q25"), (0.5, "q50"), (0.75, "q75"), (0.95, "q95")];

/// Columns of one table, added in order.
#[derive(Default)]
pub(crate) struct Table {
    columns: Vec<Column>,
}

impl Table {
    pub(crate) fn str(mut self, name: &str, v: impl IntoIterator<Item = String>) -> Self {
        let v: Vec<String> = v.into_iter().collect();
        self.columns.push(Column::new(name.into(), v));
        self
    }

    pub(crate) fn u64(mut self, name: &str, v: impl IntoIterator<Item = u64>) -> Self {
        let v: Vec<u64> = v.into_iter().collect();
        self.columns.push(Column::new(name.into(), v));
        self
    }

    /// A Float64 column; NaN becomes null (a missing value, not a number).
    pub(crate) fn f64(mut self, name: &str, v: impl IntoIterator<Item = f64>) -> Self {
        let v: Vec<Option<f64>> = v.into_iter().map(|x| if x.is_nan() { None } else { Some(x) }).collect();
        self.columns.push(Column::new(name.into(), v));
        self
    }

    /// Three columns `name`, `name_lo`, `name_hi` from an estimate.
    pub(crate) fn est<'a>(self, name: &str, v: impl IntoIterator<Item = &'a Estimate> + Clone) -> Self {
        self.f64(name, v.clone().into_iter().map(|e| e.value))
            .f64(&format!("{name}_lo"), v.clone().into_iter().map(|e| e.lo))
            .f64(&format!("{name}_hi"), v.into_iter().map(|e| e.hi))
    }

    pub(crate) fn frame(self) -> Result<DataFrame> {
        let height = self.columns.first().map_or(0, |c| c.len());
        Ok(DataFrame::new(height, self.columns)?)
    }
}

/// A figure without an interval (a paper's number).
fn point(value: f64) -> Estimate {
    Estimate { value, lo: f64::NAN, hi: f64::NAN }
}

/// Every table of `summary`, by file name.
pub fn tables(summary: &Summary) -> Result<Vec<(&'static str, DataFrame)>> {
    Ok([
        ("distribution.parquet", distribution(summary)?),
        ("validation.parquet", validation(summary)?),
        ("sensitivity.parquet", sensitivity(summary)?),
        ("sobol.parquet", sobol(summary)?),
        ("variance_split.parquet", variance_split(summary)?),
        ("pbox.parquet", super::pbox::table(&summary.pbox)?),
        ("surrogate.parquet", super::surrogate::report::table(summary)?),
    ]
    .into_iter()
    .chain(super::levels::report::tables(summary)?)
    .collect())
}

/// The table-2 layout: uq's rows (`source = "uq"`) for every output, and for the validated
/// output the experiment's and the study's own figures (`source = "experiment"`, `"study"`).
fn distribution(s: &Summary) -> Result<DataFrame> {
    struct R<'a> {
        source: String,
        reference: String,
        output: &'a str,
        n: u64,
        min: f64,
        max: f64,
        mean: Estimate,
        sd: Estimate,
        q: Vec<f64>,
    }
    let mut rows: Vec<R> = Vec::new();
    if let Some(v) = &s.validation {
        let figures = std::iter::once(("experiment", &v.experiment)).chain(v.study_simulation.iter().map(|f| ("study", f)));
        for (source, f) in figures {
            rows.push(R {
                source: source.into(),
                reference: f.source.clone(),
                output: &v.output,
                n: f.n.unwrap_or(0),
                min: f.min.unwrap_or(f64::NAN),
                max: f.max.unwrap_or(f64::NAN),
                mean: point(f.mean),
                sd: point(f.sd),
                q: vec![f64::NAN; QUANTILES.len()],
            });
        }
    }
    for d in &s.distribution {
        rows.push(R {
            source: "uq".into(),
            reference: s.study.clone(),
            output: &d.output,
            n: d.n as u64,
            min: d.min,
            max: d.max,
            mean: d.mean,
            sd: d.sd,
            q: d.quantiles.clone(),
        });
    }
    let mut t = Table::default()
        .str("source", rows.iter().map(|r| r.source.clone()))
        .str("reference", rows.iter().map(|r| r.reference.clone()))
        .str("output", rows.iter().map(|r| r.output.to_string()))
        .u64("n", rows.iter().map(|r| r.n))
        .f64("min", rows.iter().map(|r| r.min))
        .f64("max", rows.iter().map(|r| r.max))
        .est("mean", rows.iter().map(|r| &r.mean))
        .est("sd", rows.iter().map(|r| &r.sd));
    for (k, (_, name)) in QUANTILES.iter().enumerate() {
        t = t.f64(name, rows.iter().map(|r| r.q[k]));
    }
    t.frame()
}

pub(crate) fn validation(s: &Summary) -> Result<DataFrame> {
    let v: Vec<_> = s.validation.iter().collect();
    Table::default()
        .str("output", v.iter().map(|v| v.output.clone()))
        .str("experiment", v.iter().map(|v| v.experiment.source.clone()))
        .str("assumption", v.iter().map(|v| v.assumption.clone()))
        .u64("n", v.iter().map(|v| v.n as u64))
        .f64("S", v.iter().map(|v| v.s))
        .f64("D", v.iter().map(|v| v.d))
        .f64("E", v.iter().map(|v| v.e))
        .est("mean_diff_sd", v.iter().map(|v| &v.mean_diff_sd))
        .est("variance_ratio", v.iter().map(|v| &v.variance_ratio))
        .est("area_metric", v.iter().map(|v| &v.area_metric))
        .f64("u_num", v.iter().map(|v| v.u_num.as_ref().map_or(f64::NAN, |u| u.value)))
        .f64("u_input", v.iter().map(|v| v.u_input))
        .f64("u_D", v.iter().map(|v| v.u_d))
        .f64("u_val", v.iter().map(|v| v.u_val))
        .str("u_num_source", v.iter().map(|v| v.u_num.as_ref().and_then(|u| u.source.clone()).unwrap_or_else(|| if v.u_num.is_some() { String::new() } else { "missing".into() })))
        .frame()
}

fn sensitivity(s: &Summary) -> Result<DataFrame> {
    let r = &s.sensitivity;
    Table::default()
        .str("output", r.iter().map(|c| c.output.clone()))
        .str("input", r.iter().map(|c| c.input.clone()))
        .est("spearman", r.iter().map(|c| &c.spearman))
        .est("prcc", r.iter().map(|c| &c.prcc))
        .est("src", r.iter().map(|c| &c.src))
        .est("src_r2", r.iter().map(|c| &c.r2))
        .frame()
}

/// SALib's names: `S1`, `S1_conf` (half the interval's width), and the interval's ends.
fn sobol(s: &Summary) -> Result<DataFrame> {
    let r = &s.sobol;
    Table::default()
        .str("output", r.iter().map(|c| c.output.clone()))
        .str("input", r.iter().map(|c| c.input.clone()))
        .f64("S1", r.iter().map(|c| c.s1.value))
        .f64("S1_conf", r.iter().map(|c| conf(&c.s1)))
        .f64("S1_lo", r.iter().map(|c| c.s1.lo))
        .f64("S1_hi", r.iter().map(|c| c.s1.hi))
        .f64("ST", r.iter().map(|c| c.st.value))
        .f64("ST_conf", r.iter().map(|c| conf(&c.st)))
        .f64("ST_lo", r.iter().map(|c| c.st.lo))
        .f64("ST_hi", r.iter().map(|c| c.st.hi))
        .u64("N", r.iter().map(|c| c.n as u64))
        .frame()
}

/// Half the width of an interval (SALib's `_conf`).
pub fn conf(e: &Estimate) -> f64 {
    (e.hi - e.lo) / 2.0
}

fn variance_split(s: &Summary) -> Result<DataFrame> {
    let r = &s.variance_split;
    Table::default()
        .str("output", r.iter().map(|c| c.output.clone()))
        .str("method", r.iter().map(|c| c.method.to_string()))
        .u64("n_samples", r.iter().map(|c| c.n_samples as u64))
        .u64("n_runs", r.iter().map(|c| c.n_runs as u64))
        .est("var_placement", r.iter().map(|c| &c.placement))
        .est("var_parameters", r.iter().map(|c| &c.parameters))
        .est("var_interaction", r.iter().map(|c| &c.interaction))
        .est("frac_parameters", r.iter().map(|c| &c.parameter_fraction))
        .frame()
}
