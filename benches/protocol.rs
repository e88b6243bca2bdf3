//! The lock-step protocol's cost per control period: one observation out and one command
//! back with the smallest compiled controller (examples/minimal_controller.rs, blocking on
//! its input, then polling it with `--poll`), on the bundled Python example's scenario with
//! its program replaced; beside it, the paper's controller's whole update on its own
//! scenario.
//!
//! `cargo build --release --example minimal_controller && cargo bench --bench protocol`
//! prints the median (and min-max) per control period over 11 batches of 2000.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;
use testbench::control::ControllerKind;
use testbench::run::{Case, Plan};

const BATCHES: usize = 11;
const STEPS: usize = 2000;

fn plan(name: &str) -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    Plan::new(testbench::scenario::load(&path).expect("bundled scenario")).expect("plans")
}

/// Median, min and max of the time per control period of `plan`'s case 0, its plant
/// held at the start (the controller's work and, for an external one, the round trip).
fn per_period(plan: &Plan) -> (f64, f64, f64) {
    let case = Case::new(plan, 0);
    let mut plant = case.plant().expect("plant");
    let m = plant.measure();
    let mut closed_loop = case.closed_loop();
    for _ in 0..STEPS {
        closed_loop.step(&m).expect("the controller answers");
    }
    let mut per: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..STEPS {
                closed_loop
                    .step(black_box(&m))
                    .expect("the controller answers");
                black_box(closed_loop.held());
            }
            start.elapsed().as_secs_f64() / STEPS as f64
        })
        .collect();
    per.sort_by(f64::total_cmp);
    (per[BATCHES / 2], per[0], per[BATCHES - 1])
}

fn main() {
    let exe = std::env::current_exe().expect("the bench's path");
    let client = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/release")
        .join("examples/minimal_controller");
    assert!(
        client.is_file(),
        "{} is missing: cargo build --release --example minimal_controller first",
        client.display()
    );
    let external = |args: &[&str]| {
        let mut p = plan("python_force_pi.ron");
        match &mut p.controller {
            ControllerKind::External(spec) => {
                spec.command = std::iter::once(client.display().to_string())
                    .chain(args.iter().map(|a| a.to_string()))
                    .collect();
            }
            _ => unreachable!("the example is external"),
        }
        p
    };
    let paper = plan("stiffness_sweep.ron");
    println!("median time per control period, {BATCHES} batches of {STEPS}:");
    for (name, p) in [
        ("protocol round trip (minimal client)", &external(&[])),
        (
            "round trip, client polling (--poll)",
            &external(&["--poll"]),
        ),
        ("paper's controller (in process)", &paper),
    ] {
        let (median, lo, hi) = per_period(p);
        println!(
            "{name:<38} {:>8.3} us   ({:.3} - {:.3})",
            median * 1e6,
            lo * 1e6,
            hi * 1e6
        );
    }
}
