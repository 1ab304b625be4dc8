//! The analytic models as `Model`s: values, exact indices, and a delay that a cancel or a
//! deadline interrupts.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use uq::model::analytic::{Ishigami, SobolG};
use uq::model::{Model, RunContext, RunInputs, Seeds, Status};

fn eval(model: &dyn Model, names: &[&str], values: &[f64], ctx: &RunContext) -> uq::model::RunOutput {
    let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    model.evaluate(&RunInputs { run_id: 0, names: &names, values, seeds: Seeds { run: 1, placement: 2 } }, ctx)
}

fn ctx(cancel: &AtomicBool) -> RunContext<'_> {
    RunContext { deadline: None, cancel, cache_dir: None }
}

#[test]
fn ishigami_and_sobol_g_evaluate_their_formulas() {
    let no = AtomicBool::new(false);
    let m = Ishigami::default();
    // x = (pi/2, pi/2, 1): sin + 7 sin^2 + 0.1 * 1 * sin = 1 + 7 + 0.1
    let out = eval(
        &m,
        &["x1", "x2", "x3"],
        &[std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, 1.0],
        &ctx(&no),
    );
    assert_eq!(out.status, Status::Ok);
    assert!((out.get("y").unwrap() - 8.1).abs() < 1e-12);
    // a and b as inputs override the defaults: 1 + 2 * 1 + 0.5 = 3.5
    let out = eval(
        &m,
        &["x1", "x2", "x3", "a", "b"],
        &[std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, 1.0, 2.0, 0.5],
        &ctx(&no),
    );
    assert!((out.get("y").unwrap() - 3.5).abs() < 1e-12);
    let out = eval(&m, &["x1", "x3"], &[0.0, 0.0], &ctx(&no));
    assert_eq!(out.status, Status::Failed);
    assert!(out.message.contains("x2"));

    let g = SobolG::new(vec![0.0, 1.0]).unwrap();
    // (|4*0.75 - 2| + 0)/1 * (|4*0 - 2| + 1)/2 = 1 * 1.5
    let out = eval(&g, &["x1", "x2"], &[0.75, 0.0], &ctx(&no));
    assert!((out.get("y").unwrap() - 1.5).abs() < 1e-12);
    assert!(SobolG::new(vec![1.0, -2.0]).unwrap_err().field == "model.a[1]");
}

#[test]
fn exact_indices_are_consistent() {
    // G function: S1 sums below 1 (interactions), ST above; the usual coefficients
    let g = SobolG::new(vec![78.0, 12.0, 0.5, 2.0, 97.0, 33.0]).unwrap();
    let (s1, st) = (g.first_order(), g.total_order());
    assert!(s1.iter().sum::<f64>() < 1.0 && st.iter().sum::<f64>() > 1.0);
    assert!(s1.iter().zip(&st).all(|(a, b)| a <= b));
    // with one coefficient it is additive: S1 = ST = 1
    let one = SobolG::new(vec![0.5]).unwrap();
    assert!((one.first_order()[0] - 1.0).abs() < 1e-15 && (one.total_order()[0] - 1.0).abs() < 1e-15);
    // Ishigami: ST - S1 of x1 is the x1-x3 interaction, which is ST of x3
    let m = Ishigami::default();
    let (s1, st) = (m.first_order(), m.total_order());
    assert!((st[0] - s1[0] - st[2]).abs() < 1e-15);
    assert!((s1.iter().sum::<f64>() + st[2] - 1.0).abs() < 1e-15);
}

#[test]
fn delay_is_waited_and_interrupted_by_cancel_or_deadline() {
    let no = AtomicBool::new(false);
    let m = Ishigami::default();
    let names = ["x1", "x2", "x3", "delay_s"];
    let start = Instant::now();
    let out = eval(&m, &names, &[0.1, 0.2, 0.3, 0.05], &ctx(&no));
    assert_eq!(out.status, Status::Ok);
    assert!(start.elapsed() >= Duration::from_millis(50));

    // a cancel during a 60 s delay ends the run with Timeout, long before the delay is up
    let cancel = AtomicBool::new(false);
    let start = Instant::now();
    let out = std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(Duration::from_millis(50));
            cancel.store(true, Ordering::Relaxed);
        });
        eval(&m, &names, &[0.1, 0.2, 0.3, 60.0], &ctx(&cancel))
    });
    assert_eq!(out.status, Status::Timeout);
    assert!(start.elapsed() < Duration::from_secs(30));
    assert!(out.get("y").unwrap().is_nan());

    // a deadline does the same; the model's own default delay applies without the input
    let slow = Ishigami { delay: Duration::from_secs(60), ..Ishigami::default() };
    let deadline = RunContext {
        deadline: Some(Instant::now() + Duration::from_millis(30)),
        cancel: &no,
        cache_dir: None,
    };
    let out = eval(&slow, &names[..3], &[0.1, 0.2, 0.3], &deadline);
    assert_eq!(out.status, Status::Timeout);
    assert!(out.message.contains("timeout"));

    let out = eval(&m, &names, &[0.1, 0.2, 0.3, -1.0], &ctx(&no));
    assert_eq!(out.status, Status::Failed);
}
