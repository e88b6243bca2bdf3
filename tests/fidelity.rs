//! The plant is what the theory assumes, once in contact: on `paper_example.ron` the
//! simulated force response to the desired-force step matches the linear closed-loop
//! response predicted for the simulated environment and the discretised compensator.

use std::path::Path;
use testbench::run::{Case, Plan, Watch};

#[test]
fn paper_example_force_step_matches_the_linear_prediction() {
    let loaded = testbench::scenario::load(Path::new("scenarios/paper_example.ron")).unwrap();
    let p = Plan::new(loaded).unwrap();
    let case = Case::new(&p, 0);
    let outcome = case.simulate(true, &Watch::default(), None).unwrap();
    assert!(outcome.ended.is_none());
    let trace = outcome.trace.unwrap().rows;
    let tc = outcome.metrics.first_contact;
    let prediction = outcome.predicted_force.unwrap();
    let (k, predicted) = (prediction.first_row, prediction.force);
    let s = &p.loaded.scenario;
    let step = s.task.force.last_step_size();
    let window_start = tc + s.task.force.last_change();
    let (mut sum, mut n) = (0.0, 0usize);
    for (row, f_pred) in trace[k..].iter().zip(&predicted) {
        if row.t >= window_start {
            sum += (row.f_s - f_pred).powi(2);
            n += 1;
        }
    }
    let rms = (sum / n as f64).sqrt();
    println!(
        "simulated vs predicted force after the {step} N step: RMS difference {rms:.4} N = {:.3}% of the step over {n} samples",
        100.0 * rms / step
    );
    // the response settles within the 6.78 s the requirement allows
    assert!(n as f64 * s.dt() > 6.78, "the window covers the response");
    assert!(rms <= 0.02 * step, "{rms} N");
    // the response moves by the whole step, so agreement is not trivial
    let f_end = predicted[predicted.len() - 1];
    assert!((f_end - 10.0).abs() < 0.2, "{f_end}");
}
