//! The hot parts of a case, on the MuJoCo comparison task (`scenarios/bench_mujoco_task.ron`):
//! one closed-loop step and the physics step's share of it, the controller's model
//! computations and its whole update, one compensator filter update, the construction
//! of a case's world, and the floor of Rapier's step: a world with no arm at all, alone
//! and eight times over in one world.
//!
//! `cargo bench --bench hot` prints, per item, the median (and min-max) time per call
//! over 11 batches; `cargo bench --bench hot -- WORD` only the items whose name holds WORD. A std-only harness: criterion would add more to the build than it
//! adds here.

use std::hint::black_box;
use std::time::Instant;
use testbench::run::{Case, CaseTheory, Plan};

const BATCHES: usize = 11;

/// Whether item `name` is measured: `cargo bench --bench hot -- WORD` measures only the
/// items whose name holds WORD.
fn selected(name: &str) -> bool {
    let word = std::env::args().skip(1).find(|a| !a.starts_with("--"));
    word.is_none_or(|w| name.contains(&w))
}

fn measure(name: &str, calls_per_batch: usize, mut f: impl FnMut()) {
    if !selected(name) {
        return;
    }
    for _ in 0..calls_per_batch / 10 + 1 {
        f();
    }
    let per_call: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..calls_per_batch {
                f();
            }
            start.elapsed().as_secs_f64() / calls_per_batch as f64
        })
        .collect();
    report(name, per_call);
}

/// Prints the median (and min-max) of per-call times, s.
fn report(name: &str, mut per_call: Vec<f64>) {
    per_call.sort_by(f64::total_cmp);
    let us = |s: f64| s * 1e6;
    println!(
        "{name:<34} {:>9.3} us   ({:.3} - {:.3})",
        us(per_call[per_call.len() / 2]),
        us(per_call[0]),
        us(per_call[per_call.len() - 1])
    );
}

fn main() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/bench_mujoco_task.ron");
    let loaded = testbench::scenario::load(&path).expect("bundled scenario");
    let p = Plan::new(loaded).expect("bundled scenario plans");
    let params = p.nominal_params();
    let case = Case::with_params(&p, 1, params);
    let arm = p.loaded.arm.clone();
    let q0 = p.loaded.scenario.arm.q0.clone();
    let qd = vec![0.1, -0.2, 0.3];
    println!(
        "median time per call, {} batches (scenario {}):",
        BATCHES, p.loaded.scenario.name
    );

    // a physics step of the closed loop, in contact and holding 10 N
    let mut plant = case.plant().expect("plant");
    let mut controller = case.closed_loop();
    let mut m = plant.measure();
    for _ in 0..1500 {
        controller.step(&m).expect("the paper's controller");
        let tau = controller.held().to_vec();
        m = plant.step(&tau);
    }
    assert!(m.in_contact, "the bench state should be in contact");
    // the closed loop, with the plant step's share timed inside it, batch by batch (a held
    // torque would let the arm drift off the contact over the batches)
    if selected("closed-loop step") {
        const STEPS: usize = 2000;
        let (mut whole, mut in_plant) = (Vec::new(), Vec::new());
        for _ in 0..BATCHES {
            let mut plant_s = 0.0;
            let start = Instant::now();
            for _ in 0..STEPS {
                controller.step(&m).expect("the paper's controller");
                let tau = controller.held().to_vec();
                let step_start = Instant::now();
                m = black_box(plant.step(black_box(&tau)));
                plant_s += step_start.elapsed().as_secs_f64();
            }
            whole.push(start.elapsed().as_secs_f64() / STEPS as f64);
            in_plant.push(plant_s / STEPS as f64);
        }
        report("closed-loop step (controller+plant)", whole);
        report("  of which plant step (Rapier)", in_plant);
        assert!(m.in_contact, "the closed loop keeps the contact");
    }
    measure("controller update (whole law)", 2000, || {
        controller
            .step(black_box(&m))
            .expect("the paper's controller");
        black_box(controller.held());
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
    let control = p.control().expect("the paper's loop");
    let theory = p.theory().expect("the paper's loop has a theory");
    let h = testbench::lti::DiscreteTf::from_continuous(&control.compensator, 1e-3, control.method)
        .to_sos();
    let mut filter = h.filter();
    let paper = testbench::lti::parse_tf(
        "2.79141*(s+1.38506)*(s+10)*(s+40)^2/((s-0.01212)*(s+2.28354)*(s+475.35)*(s+1527.2))",
    )
    .expect("paper H");
    let mut paper_filter =
        testbench::lti::DiscreteTf::from_continuous(&paper, 1e-3, control.method)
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
        black_box(CaseTheory::of(&p, black_box(&params), None));
    });
    let env = params.environment();
    let (g, h) = (theory.g, &theory.h);
    measure("  continuous_stability", 50, || {
        black_box(testbench::robust::envelope::continuous_stability(
            &env, &g, h,
        ));
    });
    measure("  sampled_stability", 50, || {
        black_box(testbench::robust::sampled::sampled_stability(
            &env,
            &g,
            h,
            &theory.sampling,
        ));
    });
    measure("world construction (Plant::new)", 200, || {
        black_box(case.plant().expect("plant"));
    });
    let (mut floor, pairs) = floor_world(1, 1.0);
    measure("Rapier floor: no arm, 2 bodies", 2000, || {
        floor_step(&mut floor, &pairs);
    });
    let in_contact = |w: &rapier3d_f64::prelude::PhysicsWorld| {
        w.narrow_phase
            .contact_pairs()
            .filter(|c| c.has_any_active_contact())
            .count()
    };
    if selected("Rapier floor: no arm") {
        assert_eq!(in_contact(&floor), 1, "the floor world keeps its contact");
    }
    let (mut floor8, pairs8) = floor_world(8, 1.0);
    measure("Rapier floor: 8 such pairs in one world", 500, || {
        floor_step(&mut floor8, &pairs8);
    });
    if selected("8 such pairs") {
        assert_eq!(in_contact(&floor8), 8, "every pair keeps its contact");
    }
    let (mut together, pairs_together) = floor_world(8, 0.0);
    measure("Rapier floor: 8 pairs in one place", 500, || {
        floor_step(&mut together, &pairs_together);
    });
    if selected("8 pairs in one place") {
        assert_eq!(in_contact(&together), 8, "each pair touches only itself");
    }
}

/// One step of a floor world: each sphere pressed at 1 cm/s, each box held by the task's
/// nominal spring-damper (a function of its own for `callgrind --toggle-collect`).
#[inline(never)]
fn floor_step(
    w: &mut rapier3d_f64::prelude::PhysicsWorld,
    pairs: &[(
        rapier3d_f64::prelude::RigidBodyHandle,
        rapier3d_f64::prelude::RigidBodyHandle,
    )],
) {
    use rapier3d_f64::prelude::Vector;
    for &(tool, body) in pairs {
        let (z, v) = (w.bodies[body].translation().z, w.bodies[body].linvel().z);
        let rb = &mut w.bodies[body];
        rb.reset_forces(true);
        rb.add_force(Vector::new(0.0, 0.0, -1e5 * (z + 0.02) - 50.0 * v), true);
        w.bodies[tool].set_linvel(Vector::new(0.0, 0.0, -0.01), true);
    }
    w.step();
}

/// What Rapier costs before any arm: the plant's integration settings, `pairs` times a
/// 2 kg sphere on the task's 0.5 kg box (on locked axes), `apart` m from one another
/// along x, one contact each, no joints; each pair in a collision group of its own.
/// Returns the world and each pair's sphere and box. With several pairs, it measures how
/// much of a world's cost several cases in one world would share: in one place (as cases
/// must be to give the same numbers as alone) or apart.
#[allow(clippy::type_complexity)]
fn floor_world(
    pairs: usize,
    apart: f64,
) -> (
    rapier3d_f64::prelude::PhysicsWorld,
    Vec<(
        rapier3d_f64::prelude::RigidBodyHandle,
        rapier3d_f64::prelude::RigidBodyHandle,
    )>,
) {
    use rapier3d_f64::prelude::*;
    let mut w = PhysicsWorld::new();
    // the task's 1 ms step (the default)
    w.integration_parameters = testbench::sim::PhysicsSpec::default().integration_parameters();
    let handles = (0..pairs)
        .map(|i| {
            let x = i as f64 * apart;
            let group = Group::from_bits_truncate(1 << i);
            let groups = InteractionGroups::new(group, group, InteractionTestMode::And);
            let tool = RigidBodyBuilder::dynamic()
                .translation(Vector::new(x, 0.0, 0.02))
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    2.0,
                    Vector::splat(0.01),
                ))
                .locked_axes(LockedAxes::ROTATION_LOCKED)
                .gravity_scale(0.0)
                .can_sleep(false);
            let tool = w.insert_body(tool);
            w.insert_collider(
                ColliderBuilder::ball(0.02)
                    .density(0.0)
                    .collision_groups(groups)
                    .build(),
                Some(tool),
            );
            let slide = LockedAxes::ROTATION_LOCKED
                | LockedAxes::TRANSLATION_LOCKED_X
                | LockedAxes::TRANSLATION_LOCKED_Y;
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(x, 0.0, -0.02))
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    0.5,
                    Vector::splat(1e-3),
                ))
                .locked_axes(slide)
                .gravity_scale(0.0)
                .can_sleep(false);
            let body = w.insert_body(body);
            w.insert_collider(
                ColliderBuilder::cuboid(0.05, 0.05, 0.02)
                    .density(0.0)
                    .collision_groups(groups)
                    .build(),
                Some(body),
            );
            (tool, body)
        })
        .collect();
    (w, handles)
}
