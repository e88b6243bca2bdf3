//! The hot parts of a case, on the MuJoCo comparison task (`scenarios/bench_mujoco_task.ron`):
//! one physics step, the controller's model computations and its whole update, one
//! compensator filter update, and the construction of a case's world.
//!
//! `cargo bench --bench hot` prints, per item, the median (and min-max) time per call
//! over 11 batches. A std-only harness: criterion would add more to the build than it
//! adds here.

use std::hint::black_box;
use std::time::Instant;
use testbench::run::Prepared;

const BATCHES: usize = 11;

fn measure(name: &str, calls_per_batch: usize, mut f: impl FnMut()) {
    for _ in 0..calls_per_batch / 10 + 1 {
        f();
    }
    let mut per_call: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..calls_per_batch {
                f();
            }
            start.elapsed().as_secs_f64() / calls_per_batch as f64
        })
        .collect();
    per_call.sort_by(f64::total_cmp);
    let us = |s: f64| s * 1e6;
    println!(
        "{name:<34} {:>9.3} us   ({:.3} - {:.3})",
        us(per_call[BATCHES / 2]),
        us(per_call[0]),
        us(per_call[BATCHES - 1])
    );
}

fn main() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/bench_mujoco_task.ron");
    let loaded = testbench::scenario::load(&path).expect("bundled scenario");
    let p = Prepared::new(loaded).expect("bundled scenario prepares");
    let params = p.nominal_params();
    let arm = p.loaded.arm.clone();
    let q0 = p.loaded.scenario.arm.q0.clone();
    let qd = vec![0.1, -0.2, 0.3];
    println!(
        "median time per call, {} batches (scenario {}):",
        BATCHES, p.loaded.scenario.name
    );

    // a physics step of the closed loop, in contact and holding 10 N
    let mut plant = p.plant(&params, 1).expect("plant");
    let mut controller = p.controller(&params);
    let mut m = plant.measure();
    for _ in 0..1500 {
        let tau = controller.torque(&m).to_vec();
        m = plant.step(&tau);
    }
    assert!(m.in_contact, "the bench state should be in contact");
    let tau = controller.torque(&m).to_vec();
    measure("plant step (Rapier, in contact)", 2000, || {
        black_box(plant.step(black_box(&tau)));
    });
    let m = plant.measure();
    measure("controller update (whole law)", 2000, || {
        black_box(controller.torque(black_box(&m)));
    });
    measure("closed-loop step (controller+plant)", 2000, || {
        let tau = controller.torque(&m).to_vec();
        black_box(plant.step(&tau));
    });
    measure("model: frames (FK)", 20000, || {
        black_box(arm.frames(black_box(&q0)));
    });
    measure("model: mass matrix M (CRBA)", 20000, || {
        black_box(arm.mass_matrix(black_box(&q0)));
    });
    measure("model: bias v (RNEA)", 20000, || {
        black_box(arm.bias(black_box(&q0), black_box(&qd)));
    });
    measure("model: Jacobian J", 20000, || {
        black_box(arm.jacobian(black_box(&q0)));
    });
    measure("model: Jdot qdot", 20000, || {
        black_box(arm.jacobian_dot_qdot(black_box(&q0), black_box(&qd)));
    });
    let h = testbench::lti::DiscreteTf::from_continuous(&p.compensator, 1e-3, p.method).to_sos();
    let mut filter = h.filter();
    let paper = testbench::lti::parse_tf(
        "2.79141*(s+1.38506)*(s+10)*(s+40)^2/((s-0.01212)*(s+2.28354)*(s+475.35)*(s+1527.2))",
    )
    .expect("paper H");
    let mut paper_filter = testbench::lti::DiscreteTf::from_continuous(&paper, 1e-3, p.method)
        .to_sos()
        .filter();
    let mut e = 0.0_f64;
    measure("compensator update (0.05/s)", 200000, || {
        e = black_box(filter.step(black_box(e.sin())));
    });
    measure("compensator update (paper H, 4th)", 200000, || {
        e = black_box(paper_filter.step(black_box(e.sin())));
    });
    measure("case theory (continuous + sampled)", 50, || {
        black_box(p.case_theory(black_box(&params), None));
    });
    let env = Prepared::environment(&params);
    let (g, h) = (p.theory.g, &p.theory.h);
    measure("  continuous_stability", 50, || {
        black_box(testbench::robust::envelope::continuous_stability(
            &env, &g, h,
        ));
    });
    measure("  sampled_stability", 50, || {
        black_box(testbench::robust::envelope::sampled_stability(
            &env,
            &g,
            h,
            &p.theory.sampling,
        ));
    });
    measure("world construction (Plant::new)", 200, || {
        black_box(p.plant(&params, 1).expect("plant"));
    });
}
