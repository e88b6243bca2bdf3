//! The robot's joint servo of the `Position` and `Velocity` interfaces, simulated in the
//! plant at the physics rate: each joint follows the second-order (first-order) response
//! of its bandwidth on the Rapier multibody, gravity and the joints' coupling included.

mod common;

use common::far_body;
use std::f64::consts::TAU;
use std::path::Path;
use testbench::model::Arm;
use testbench::sim::{
    Actuators, CommandInterface, PhysicsSpec, Plant, PositionServo, RigSpec, SensorSpec,
    VelocityServo,
};

const Q0: [f64; 3] = [-0.3, 1.2, std::f64::consts::FRAC_PI_2 - 0.9];

fn planar3() -> Arm {
    Arm::from_urdf_file(Path::new("assets/planar3.urdf"), None).unwrap()
}

/// `arm` at rest at `Q0` in `interface`, at physics step `dt`, its joints without friction.
fn plant(arm: &Arm, interface: CommandInterface, dt: f64) -> Plant {
    let physics = PhysicsSpec {
        dt,
        actuators: Actuators {
            friction: false,
            ..Actuators::default()
        },
        ..PhysicsSpec::default()
    };
    Plant::of(&RigSpec {
        arm,
        q0: &Q0,
        contact: &far_body(),
        physics: &physics,
        sensor: SensorSpec::default(),
        seed: 1,
        interface,
    })
    .unwrap()
}

/// The joint positions and velocities after each of `steps` steps of `interface` held at
/// `command`, at physics step `dt`.
fn respond(
    interface: CommandInterface,
    command: &[f64],
    steps: usize,
    dt: f64,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut plant = plant(&planar3(), interface, dt);
    (0..steps)
        .map(|_| {
            let m = plant.step(command);
            (m.q, m.qd)
        })
        .collect()
}

#[test]
fn each_joint_of_the_position_servo_follows_its_critically_damped_step_response() {
    let (f, dt) = (5.0, 1e-4);
    let w = TAU * f;
    let step = [0.05, -0.08, 0.1];
    let target: Vec<f64> = Q0.iter().zip(step).map(|(q, s)| q + s).collect();
    let servo = CommandInterface::Position(PositionServo {
        bandwidth: f,
        damping_ratio: 1.0,
    });
    let states = respond(servo, &target, 4000, dt);
    let mut worst: f64 = 0.0;
    for (k, (q, _)) in states.iter().enumerate() {
        let t = (k + 1) as f64 * dt;
        for i in 0..3 {
            // q(t) = q_t - s (1 + w t) e^(-w t)
            let expected = target[i] - step[i] * (1.0 + w * t) * (-w * t).exp();
            worst = worst.max((q[i] - expected).abs() / step[i].abs());
        }
    }
    println!("worst deviation from the analytic response: {worst:.2e} of the step");
    // the explicit servo and the multibody's integration err by O(w dt) = 3e-3
    assert!(worst < 5e-3, "{worst}");
    let (q_end, qd_end) = states.last().unwrap();
    for i in 0..3 {
        assert!((q_end[i] - target[i]).abs() < 1e-4 * step[i].abs() + 1e-9);
        assert!(qd_end[i].abs() < 1e-3);
    }
}

#[test]
fn the_velocity_servo_reaches_its_target_speed_with_its_time_constant() {
    let (f, dt) = (5.0, 1e-4);
    let w = TAU * f;
    let speed = [0.2, -0.1, 0.3];
    let servo = CommandInterface::Velocity(VelocityServo { bandwidth: f });
    let states = respond(servo, &speed, 3000, dt);
    let mut worst: f64 = 0.0;
    for (k, (_, qd)) in states.iter().enumerate() {
        let t = (k + 1) as f64 * dt;
        for i in 0..3 {
            let expected = speed[i] * (1.0 - (-w * t).exp());
            worst = worst.max((qd[i] - expected).abs() / speed[i].abs());
        }
    }
    println!("worst deviation from the analytic response: {worst:.2e} of the speed");
    assert!(worst < 5e-3, "{worst}");
}

#[test]
fn a_position_servo_keeps_the_urdf_speed_limit() {
    // planar3 with `<limit velocity="0.5">`: a target 1 rad away asks w/2 = 31 rad/s
    let mut arm = planar3();
    for j in &mut arm.joints {
        j.velocity = Some(0.5);
    }
    let target: Vec<f64> = Q0.iter().map(|q| q + 1.0).collect();
    let servo = CommandInterface::Position(PositionServo {
        bandwidth: 10.0,
        damping_ratio: 1.0,
    });
    let mut plant = plant(&arm, servo, 1e-4);
    let mut fastest = [0.0f64; 3];
    let mut reported = false;
    for _ in 0..30_000 {
        let m = plant.step(&target);
        for (f, v) in fastest.iter_mut().zip(&m.qd) {
            *f = f.max(v.abs());
        }
        reported |= m.too_fast || m.saturated;
    }
    let m = plant.measure();
    println!("fastest {fastest:?} rad/s, limit 0.5");
    for (i, f) in fastest.iter().enumerate() {
        // the velocity loop overshoots its bound by its own transient only
        assert!(*f <= 0.5 * 1.01 && *f > 0.499, "joint {i}: {f}");
        assert!(
            (m.q[i] - target[i]).abs() < 1e-6,
            "joint {i} ends at its target"
        );
    }
    assert!(!reported, "neither over the limit nor saturated");
}
