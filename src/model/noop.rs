//! `noop`: a model that does (almost) nothing, to measure the runner's own per-run cost and to
//! test the runner end to end with a model whose answer is known exactly.
//!
//! Outputs `y = x1 + ... + x8` (absent inputs count 0) and `u`, the first uniform of the generator
//! seeded with the run seed, so a result row proves which inputs and seed it was computed from.
//! `delay_s` makes a run last that long (in slices, honouring the deadline and Ctrl-C), so tests
//! can kill a worker in the middle of a run.

use crate::model::{Model, RunContext, RunInputs, RunOutput, Status};
use crate::stats::seed::{rng, uniform_open};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

pub struct Noop;

const XS: [&str; 8] = ["x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8"];

impl Model for Noop {
    fn input_names(&self) -> Vec<String> {
        XS.iter().map(|s| s.to_string()).chain(["delay_s".to_string()]).collect()
    }

    fn output_names(&self) -> Vec<String> {
        vec!["y".into(), "u".into()]
    }

    fn evaluate(&self, inputs: &RunInputs, ctx: &RunContext) -> RunOutput {
        let delay = inputs.get("delay_s").unwrap_or(0.0);
        if delay > 0.0 {
            let end = Instant::now() + Duration::from_secs_f64(delay);
            loop {
                let now = Instant::now();
                if now >= end {
                    break;
                }
                if ctx.cancel.load(Ordering::Relaxed) || ctx.deadline.is_some_and(|d| now >= d) {
                    return RunOutput {
                        status: Status::Timeout,
                        message: "stopped before the delay was over".into(),
                        outputs: vec![("y".into(), f64::NAN), ("u".into(), f64::NAN)],
                    };
                }
                std::thread::sleep((end - now).min(Duration::from_millis(10)));
            }
        }
        let y: f64 = XS.iter().filter_map(|x| inputs.get(x)).sum();
        let u = uniform_open(&mut rng(inputs.seeds.run));
        RunOutput { status: Status::Ok, message: String::new(), outputs: vec![("y".into(), y), ("u".into(), u)] }
    }
}
