//! Writing `summary/` at once: everything goes into a temporary folder beside it, which then
//! replaces the old summary by rename, so a reader sees the old summary or the new one, never
//! half of one, and a failed summarize leaves the old one in place.
//!
//! A [`Section`] is content made elsewhere (the comparison with other folders) that joins a
//! summary's report, tables, figures and JSON, or stands alone in a folder of its own.

use super::figures::{Figure, figures};
use crate::results::Results;
use super::report::Block;
use super::{Summary, headline, report, tables};
use anyhow::{Context, Result};
use polars::prelude::DataFrame;
use std::path::{Path, PathBuf};

pub use crate::results::SUMMARY_DIR;

/// Extra content for a summary: report blocks (whose `Block::Figure(i)` index `figures`),
/// Parquet tables by file name, and a JSON value under `key` of `summary.json`.
pub struct Section {
    pub key: String,
    pub blocks: Vec<Block>,
    pub figures: Vec<Figure>,
    pub tables: Vec<(String, DataFrame)>,
    pub json: serde_json::Value,
}

/// The files of a summary, by path relative to `summary/`.
pub fn files(results: &Results, summary: &Summary) -> Result<Vec<(String, Vec<u8>)>> {
    files_with(results, summary, Vec::new())
}

/// The files of a summary with `sections` appended (report, tables, figures, JSON).
pub fn files_with(results: &Results, summary: &Summary, sections: Vec<Section>) -> Result<Vec<(String, Vec<u8>)>> {
    let mut figs: Vec<Figure> = figures(results, summary);
    let mut doc = report::document(results, summary, &figs);
    let mut tables: Vec<(String, DataFrame)> = tables::tables(summary)?.into_iter().map(|(n, df)| (n.to_string(), df)).collect();
    let mut json = headline::headline(summary);
    // The fitted surrogates, for `uq predict`.
    let mut saved = Vec::new();
    for s in &summary.surrogate {
        saved.push((format!("surrogate-{}.json", super::figures::slug(&s.output)), serde_json::to_vec_pretty(&s.model)?));
    }
    for s in sections {
        let offset = figs.len();
        doc.extend(s.blocks.into_iter().map(|b| if let Block::Figure(i) = b { Block::Figure(offset + i) } else { b }));
        figs.extend(s.figures);
        tables.extend(s.tables);
        json[s.key.as_str()] = s.json;
    }
    let mut files = render(&format!("uq summary: {}", summary.study), &doc, figs, tables, &json)?;
    files.extend(saved);
    Ok(files)
}

/// The files of a folder holding one section alone, titled `title`.
pub fn section_files(title: &str, section: Section) -> Result<Vec<(String, Vec<u8>)>> {
    render(title, &section.blocks, section.figures, section.tables, &section.json)
}

fn render(title: &str, doc: &[Block], figs: Vec<Figure>, tables: Vec<(String, DataFrame)>, json: &serde_json::Value) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    for (name, mut df) in tables {
        let mut bytes = Vec::new();
        polars::prelude::ParquetWriter::new(&mut bytes).finish(&mut df).with_context(|| format!("encoding {name}"))?;
        files.push((name, bytes));
    }
    let json = serde_json::to_string_pretty(json)? + "\n";
    files.push(("summary.json".into(), json.into_bytes()));
    files.push(("report.md".into(), report::markdown(doc, &figs).into_bytes()));
    files.push(("report.html".into(), report::html(title, doc, &figs).into_bytes()));
    files.extend(figs.into_iter().map(|f| (format!("figures/{}", f.file), f.svg.into_bytes())));
    Ok(files)
}

/// Writes `dir/summary/` from scratch.
pub fn write(dir: &Path, results: &Results, summary: &Summary) -> Result<PathBuf> {
    write_folder(&dir.join(SUMMARY_DIR), &files(results, summary)?)
}

/// Writes `files` as the folder `target`, replacing what was there at once.
pub fn write_folder(target: &Path, files: &[(String, Vec<u8>)]) -> Result<PathBuf> {
    crate::results::atomic::write_dir(target, files)
}
