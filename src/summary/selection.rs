//! Which runs a summary uses, which it drops, and why.
//!
//! A run is usable when its status is `ok`. A Saltelli design is used by whole samples: the
//! estimators pair `A`, `B` and every `AB:<input>` row of one sample, so a sample with any run
//! failed or not yet finished is dropped whole, never row by row (a lone row would bias the
//! indices). Likewise a design whose samples share placements (crossed: a grid with
//! `placement = "shared"`) holds back, while it runs, every placement with a run not yet finished,
//! so the samples are compared on the same placements. Other designs use every `ok` run.

use crate::results::Results;
use std::collections::BTreeMap;

/// The structure of the design, read from the plan's blocks, samples and placements.
#[derive(Debug, Clone, PartialEq)]
pub enum Design {
    /// `A`, `B` and `AB:<input>` blocks, the inputs in plan column order.
    Saltelli { inputs: Vec<String> },
    /// Several parameter samples, each with several placement replicates of its own.
    Nested,
    /// Several parameter samples sharing one set of placements (every sample runs each one).
    Crossed,
    /// One parameter set, several placements (the table-2 placement study).
    Placement,
    /// Independent samples (Monte Carlo, Latin hypercube, Sobol sequence, grid).
    Sample,
}

impl Design {
    pub fn name(&self) -> &'static str {
        match self {
            Design::Saltelli { .. } => "saltelli",
            Design::Nested => "nested",
            Design::Crossed => "crossed",
            Design::Placement => "placement",
            Design::Sample => "sample",
        }
    }
}

/// The runs of one complete Saltelli sample, as indices into [`Results::plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliSample {
    pub sample: u64,
    pub replicate: u64,
    pub a: usize,
    pub b: usize,
    /// One per input of [`Design::Saltelli`], in that order.
    pub ab: Vec<usize>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    pub design: Design,
    pub n_planned: usize,
    /// Runs with a result row (any status).
    pub n_done: usize,
    pub n_ok: usize,
    pub n_failed: usize,
    pub n_pending: usize,
    /// Non-`ok` runs by status.
    pub failed_by_status: BTreeMap<String, usize>,
    /// The rows the distribution and the correlation measures use, as indices into the plan
    /// (for Saltelli the `A` and `B` rows of complete samples: independent draws of the inputs).
    pub rows: Vec<usize>,
    /// Every run that enters some estimate (for Saltelli all blocks of complete samples).
    pub n_used: usize,
    /// `ok` runs left out (for Saltelli: those of incomplete samples).
    pub n_dropped: usize,
    /// Complete Saltelli samples, by sample index.
    pub saltelli: Vec<SaltelliSample>,
    /// How failures and missing runs were handled, in words for the report.
    pub rule: String,
}

impl Selection {
    pub fn of(results: &Results) -> Selection {
        let design = design(results);
        let n_planned = results.plan.len();
        let in_plan = |id: &u64| results.plan.binary_search_by_key(id, |r| r.run_id).is_ok();
        let done: Vec<_> = results.finished.values().filter(|r| in_plan(&r.run_id)).collect();
        let n_ok = done.iter().filter(|r| r.ok()).count();
        let mut failed_by_status = BTreeMap::new();
        for r in done.iter().filter(|r| !r.ok()) {
            *failed_by_status.entry(r.status.clone()).or_insert(0) += 1;
        }
        let ok = |i: usize| results.finished.get(&results.plan[i].run_id).is_some_and(|r| r.ok());
        let mut sel = Selection {
            design: design.clone(),
            n_planned,
            n_done: done.len(),
            n_ok,
            n_failed: done.len() - n_ok,
            n_pending: n_planned - done.len(),
            failed_by_status,
            rows: Vec::new(),
            n_used: 0,
            n_dropped: 0,
            saltelli: Vec::new(),
            rule: String::new(),
        };
        match &design {
            Design::Saltelli { inputs } => {
                let (complete, failed, pending) = saltelli_samples(results, inputs, &ok);
                sel.n_used = complete.len() * (inputs.len() + 2);
                sel.n_dropped = n_ok - sel.n_used;
                sel.rows = complete.iter().flat_map(|s| [s.a, s.b]).collect();
                sel.rows.sort_unstable();
                sel.rule = format!(
                    "Saltelli samples are used whole: {} of {} complete; {} dropped whole ({} with a failed run, {} with runs not yet finished), leaving out {} ok runs",
                    complete.len(),
                    complete.len() + failed + pending,
                    failed + pending,
                    failed,
                    pending,
                    sel.n_dropped
                );
                sel.saltelli = complete;
            }
            Design::Crossed => {
                // A placement still running at some sample would enter only the samples it has
                // reached, and the samples' means would differ by placement noise the pairing
                // is there to remove: while the study is in progress a placement is used whole.
                let is_done = |i: usize| results.finished.contains_key(&results.plan[i].run_id);
                let placements_of = |rows: &mut dyn Iterator<Item = usize>| {
                    let mut p: Vec<u64> = rows.map(|i| results.plan[i].seeds.placement).collect();
                    p.sort_unstable();
                    p.dedup();
                    p
                };
                let open = placements_of(&mut (0..n_planned).filter(|&i| !is_done(i)));
                let placements = placements_of(&mut (0..n_planned));
                let held = |i: usize| open.binary_search(&results.plan[i].seeds.placement).is_ok();
                sel.rows = (0..n_planned).filter(|&i| ok(i) && !held(i)).collect();
                sel.n_used = sel.rows.len();
                sel.n_dropped = n_ok - sel.n_used;
                sel.rule = format!(
                    "shared placements are used whole while the study runs: {} of {} placements finished at every sample; {} held back with runs not yet finished, leaving out {} ok runs; {} failed runs are left out",
                    placements.len() - open.len(),
                    placements.len(),
                    open.len(),
                    sel.n_dropped,
                    sel.n_failed
                );
            }
            _ => {
                sel.rows = (0..n_planned).filter(|&i| ok(i)).collect();
                sel.n_used = sel.rows.len();
                sel.rule = format!("every ok run is used; {} failed and {} pending runs are left out", sel.n_failed, sel.n_pending);
            }
        }
        sel
    }
}

/// The design's structure from the plan alone, so a partly run study reads the same as a full one.
fn design(results: &Results) -> Design {
    let is_ab = |b: &str| b.starts_with("AB:");
    if results.plan.iter().any(|r| is_ab(&r.block)) {
        let named: Vec<&str> = results.plan.iter().filter_map(|r| r.block.strip_prefix("AB:")).collect();
        let inputs = results.inputs.iter().filter(|i| named.contains(&i.as_str())).cloned().collect();
        return Design::Saltelli { inputs };
    }
    let distinct = |f: &dyn Fn(&crate::results::PlannedRun) -> u64| {
        let mut v: Vec<u64> = results.plan.iter().map(f).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    let samples = distinct(&|r| r.sample);
    let placements = distinct(&|r| r.seeds.placement);
    let replicates = distinct(&|r| r.replicate);
    let cells = {
        let mut v: Vec<(u64, u64)> = results.plan.iter().map(|r| (r.sample, r.replicate)).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    match (samples > 1, placements > 1 && replicates > 1) {
        (true, true) if placements == cells => Design::Nested,
        (true, true) => Design::Crossed,
        (false, true) => Design::Placement,
        // One sample whose placements vary without replicate numbers is still a placement study.
        (false, false) if placements > 1 => Design::Placement,
        _ => Design::Sample,
    }
}

/// Complete samples, and the numbers of incomplete ones with a failed run / with runs pending.
fn saltelli_samples(results: &Results, inputs: &[String], ok: &dyn Fn(usize) -> bool) -> (Vec<SaltelliSample>, usize, usize) {
    // Plan indices per sample (and placement replicate, when replicates are nested in the design).
    let mut by_sample: BTreeMap<(u64, u64), Vec<usize>> = BTreeMap::new();
    for (i, r) in results.plan.iter().enumerate() {
        by_sample.entry((r.sample, r.replicate)).or_default().push(i);
    }
    let (mut complete, mut failed, mut pending) = (Vec::new(), 0, 0);
    for ((sample, replicate), rows) in by_sample {
        let find = |block: &str| rows.iter().copied().find(|&i| results.plan[i].block == block);
        let all: Option<(usize, usize, Vec<usize>)> = (|| {
            Some((find("A")?, find("B")?, inputs.iter().map(|n| find(&format!("AB:{n}"))).collect::<Option<Vec<_>>>()?))
        })();
        let is_done = |i: usize| results.finished.contains_key(&results.plan[i].run_id);
        let any_failed = rows.iter().any(|&i| is_done(i) && !ok(i));
        match all {
            Some((a, b, ab)) if rows.iter().all(|&i| ok(i)) => complete.push(SaltelliSample { sample, replicate, a, b, ab }),
            // A sample the plan itself left without all its blocks can never be used: failed.
            Some(_) if !any_failed => pending += 1,
            _ => failed += 1,
        }
    }
    (complete, failed, pending)
}
