//! Writing `summary/` at once: everything goes into a temporary folder beside it, which then
//! replaces the old summary by rename, so a reader sees the old summary or the new one, never
//! half of one, and a failed summarize leaves the old one in place.

use super::figures::{Figure, figures};
use super::read::Results;
use super::{Summary, headline, report, tables};
use anyhow::{Context, Result};
use std::fs;
use std::path::{Path, PathBuf};

pub const SUMMARY_DIR: &str = "summary";

/// The files of a summary, by path relative to `summary/`.
pub fn files(results: &Results, summary: &Summary) -> Result<Vec<(String, Vec<u8>)>> {
    let figs: Vec<Figure> = figures(results, summary);
    let doc = report::document(results, summary, &figs);
    let mut files = Vec::new();
    for (name, mut df) in tables::tables(summary)? {
        let mut bytes = Vec::new();
        polars::prelude::ParquetWriter::new(&mut bytes).finish(&mut df).with_context(|| format!("encoding {name}"))?;
        files.push((name.to_string(), bytes));
    }
    let json = serde_json::to_string_pretty(&headline::headline(summary))? + "\n";
    files.push(("summary.json".into(), json.into_bytes()));
    files.push(("report.md".into(), report::markdown(&doc, &figs).into_bytes()));
    files.push(("report.html".into(), report::html(&format!("uq summary: {}", summary.study), &doc, &figs).into_bytes()));
    files.extend(figs.into_iter().map(|f| (format!("figures/{}", f.file), f.svg.into_bytes())));
    Ok(files)
}

/// Writes `dir/summary/` from scratch.
pub fn write(dir: &Path, results: &Results, summary: &Summary) -> Result<PathBuf> {
    let files = files(results, summary)?;
    let target = dir.join(SUMMARY_DIR);
    let tmp = dir.join(format!(".{SUMMARY_DIR}.tmp-{}", std::process::id()));
    let old = dir.join(format!(".{SUMMARY_DIR}.old-{}", std::process::id()));
    let result = (|| -> Result<()> {
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir_all(tmp.join("figures")).with_context(|| format!("creating {}", tmp.display()))?;
        for (name, bytes) in &files {
            fs::write(tmp.join(name), bytes).with_context(|| format!("writing {}", tmp.join(name).display()))?;
        }
        if target.exists() {
            fs::rename(&target, &old).with_context(|| format!("moving the old {} aside", target.display()))?;
        }
        fs::rename(&tmp, &target).with_context(|| format!("renaming {} to {}", tmp.display(), target.display()))?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = fs::remove_dir_all(&tmp);
        // Put the old summary back if the new one did not make it.
        if old.exists() && !target.exists() {
            let _ = fs::rename(&old, &target);
        }
        return Err(e);
    }
    if old.exists() {
        fs::remove_dir_all(&old).with_context(|| format!("removing {}", old.display()))?;
    }
    Ok(target)
}
