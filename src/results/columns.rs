//! Parquet files and their columns as the results folder stores them: integer columns of any
//! integer type read as `u64` (a null is an error), numbers as `f64` (a null is NaN), strings
//! (a null is the empty string).

use super::atomic;
use anyhow::{Context, Result};
use polars::prelude::*;
use std::path::Path;

/// Writes `df` as the Parquet file `path`, atomically.
pub fn write_parquet(df: &mut DataFrame, path: &Path) -> Result<()> {
    write_parquet_failpoint(df, path, None)
}

/// [`write_parquet`] with a failpoint before the rename (see [`atomic::write_with_failpoint`]).
pub fn write_parquet_failpoint(df: &mut DataFrame, path: &Path, at: Option<&'static str>) -> Result<()> {
    atomic::write_with_failpoint(path, at, |f| {
        ParquetWriter::new(f).finish(df)?;
        Ok(())
    })
}

pub fn read_parquet(path: &Path) -> Result<DataFrame> {
    let f = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    anyhow::Context::with_context(ParquetReader::new(f).finish(), || format!("reading {}", path.display()))
}

fn column<'a>(df: &'a DataFrame, name: &str) -> Result<&'a Column> {
    df.column(name).map_err(|_| anyhow::anyhow!("column `{name}` is missing (see docs/results-format.md)"))
}

pub fn has_column(df: &DataFrame, name: &str) -> bool {
    df.column(name).is_ok()
}

/// An integer column as `u64` (any integer type); a null is an error.
pub fn u64_column(df: &DataFrame, name: &str) -> Result<Vec<u64>> {
    let c = anyhow::Context::with_context(column(df, name)?.cast(&DataType::UInt64), || format!("column `{name}` is not an integer"))?;
    let ca = c.u64()?;
    ca.iter().map(|v| v.ok_or_else(|| anyhow::anyhow!("column `{name}` has a null"))).collect()
}

/// A numeric column as `f64`; a null is NaN (a value that does not exist).
pub fn f64_column(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    let c = anyhow::Context::with_context(column(df, name)?.cast(&DataType::Float64), || format!("column `{name}` is not a number"))?;
    Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// A numeric column as `f64`, or NaN throughout if the file has no such column (a part written
/// before the column existed).
pub fn f64_column_or_nan(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    if has_column(df, name) { f64_column(df, name) } else { Ok(vec![f64::NAN; df.height()]) }
}

/// A string column; a null is the empty string.
pub fn str_column(df: &DataFrame, name: &str) -> Result<Vec<String>> {
    let ca = anyhow::Context::with_context(column(df, name)?.str(), || format!("column `{name}` is not a string"))?;
    Ok(ca.iter().map(|v| v.unwrap_or("").to_string()).collect())
}
