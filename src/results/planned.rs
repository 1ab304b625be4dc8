//! `plan.parquet`: one row per planned run, and the plan's columns every part file repeats.

use super::columns::{str_column, u64_column, f64_column};
use crate::model::Seeds;
pub use crate::study::PlannedRun;
use anyhow::Result;
use polars::prelude::*;

/// The plan's own columns (docs/results-format.md); every other column of `plan.parquet` is an
/// input.
pub const PLAN_COLUMNS: [&str; 6] = ["run_id", "block", "sample", "replicate", "seed_run", "seed_placement"];

/// The input columns of a plan frame, in file order.
pub fn plan_input_columns(df: &DataFrame) -> Vec<String> {
    df.get_column_names().into_iter().map(|n| n.to_string()).filter(|n| !PLAN_COLUMNS.contains(&n.as_str())).collect()
}

/// The plan's columns of `runs`, for `plan.parquet` and every part file.
pub fn plan_frame<'a>(input_names: &[String], runs: impl IntoIterator<Item = &'a PlannedRun>) -> Result<DataFrame> {
    let runs: Vec<&PlannedRun> = runs.into_iter().collect();
    let u64s = |f: fn(&PlannedRun) -> u64| runs.iter().map(|r| f(r)).collect::<Vec<u64>>();
    let mut cols = vec![
        Column::new("run_id".into(), u64s(|r| r.run_id)),
        Column::new("block".into(), runs.iter().map(|r| r.block.as_str()).collect::<Vec<&str>>()),
        Column::new("sample".into(), u64s(|r| r.sample)),
        Column::new("replicate".into(), u64s(|r| r.replicate)),
        Column::new("seed_run".into(), u64s(|r| r.seeds.run)),
        Column::new("seed_placement".into(), u64s(|r| r.seeds.placement)),
    ];
    for (j, name) in input_names.iter().enumerate() {
        cols.push(Column::new(name.as_str().into(), runs.iter().map(|r| r.values[j]).collect::<Vec<f64>>()));
    }
    Ok(DataFrame::new(runs.len(), cols)?)
}

/// Reads the plan's columns back into runs, in `run_id` order: the one reader of `plan.parquet`.
/// A missing column or a `run_id` given twice is an error; a null input is NaN.
pub fn planned_runs(df: &DataFrame, input_names: &[String]) -> Result<Vec<PlannedRun>> {
    let run_id = u64_column(df, "run_id")?;
    let block = str_column(df, "block")?;
    let sample = u64_column(df, "sample")?;
    let replicate = u64_column(df, "replicate")?;
    let seed_run = u64_column(df, "seed_run")?;
    let seed_placement = u64_column(df, "seed_placement")?;
    let inputs: Vec<Vec<f64>> = input_names.iter().map(|n| f64_column(df, n)).collect::<Result<_>>()?;
    let mut runs: Vec<PlannedRun> = (0..df.height())
        .map(|i| PlannedRun {
            run_id: run_id[i],
            block: block[i].clone(),
            sample: sample[i],
            replicate: replicate[i],
            seeds: Seeds { run: seed_run[i], placement: seed_placement[i] },
            values: inputs.iter().map(|c| c[i]).collect(),
        })
        .collect();
    runs.sort_by_key(|r| r.run_id);
    if let Some(w) = runs.windows(2).find(|w| w[0].run_id == w[1].run_id) {
        anyhow::bail!("run_id {} appears twice in the plan", w[0].run_id);
    }
    Ok(runs)
}
