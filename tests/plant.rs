//! The plant is what the paper assumes: static contact, the environment's own dynamics,
//! agreement of the Rapier multibody with the model, determinism. Margins are printed
//! (`cargo test --test plant -- --nocapture`).

mod common;

use common::far_body;
use nalgebra::{DVector, Vector3};
use std::path::Path;
use testbench::model::{Arm, Shape};
use testbench::sim::{Actuators, ContactBodySpec, Integrator, PhysicsSpec, Plant, SensorSpec};

fn planar3() -> Arm {
    Arm::from_urdf_file(Path::new("assets/planar3.urdf"), None).unwrap()
}
fn ur5e() -> Arm {
    Arm::from_urdf_file(Path::new("assets/ur5e_like.urdf"), None).unwrap()
}

/// q0 of the MuJoCo comparison task: link 3 points straight down, ee at (0.630779, 0, 0.404877).
const Q0: [f64; 3] = [-0.3, 1.2, std::f64::consts::FRAC_PI_2 - 0.9];

fn body_below_tool(arm: &Arm, q0: &[f64], k: f64, c: f64, gap: f64) -> ContactBodySpec {
    let p = arm.frames(q0).world_from_tool.translation.vector;
    ContactBodySpec {
        mass: 0.5,
        damping: c,
        stiffness: k,
        surface_point: [p.x, p.y, p.z - 0.02 - gap],
        normal: [0.0, 0.0, 1.0],
        half_extents: [0.05, 0.05, 0.02],
        friction: 0.0,
        face: Default::default(),
    }
}

/// Presses down with `force` along -z while holding x and the tool's pitch with a PD;
/// gravity compensation from the model. Returns the last measurement.
fn press(k: f64, force: f64, seconds: f64, dt: f64) -> testbench::sim::Measurement {
    let arm = planar3();
    let c = 2.0 * 0.7 * (k * 0.5f64).sqrt();
    press_on(
        &arm,
        &body_below_tool(&arm, &Q0, k, c, 0.001),
        force,
        seconds,
        dt,
    )
}

/// [`press`] with `arm` on the contact body `spec`.
fn press_on(
    arm: &Arm,
    spec: &ContactBodySpec,
    force: f64,
    seconds: f64,
    dt: f64,
) -> testbench::sim::Measurement {
    let (arm, spec) = (arm.clone(), *spec);
    let physics = PhysicsSpec {
        dt,
        ..PhysicsSpec::default()
    };
    let mut plant = Plant::new(&arm, &Q0, &spec, &physics, SensorSpec::default(), 1).unwrap();
    let x_target = arm.frames(&Q0).world_from_tool.translation.x;
    let mut m = plant.measure();
    for _ in 0..(seconds / plant.dt()) as usize {
        let j = arm.jacobian(&m.q);
        let pos = m.world_from_tool.translation.vector;
        let pitch_rate = m.tool_twist[4];
        let (rot_axis, rot_angle) = m
            .world_from_tool
            .rotation
            .axis_angle()
            .map_or((Vector3::y(), 0.0), |(a, t)| (a.into_inner(), t));
        let pitch = (rot_axis * rot_angle).y - std::f64::consts::FRAC_PI_2;
        let wrench = DVector::from_column_slice(&[
            400.0 * (x_target - pos.x) - 40.0 * m.tool_twist[0],
            0.0,
            -force - 20.0 * m.tool_twist[2],
            0.0,
            -40.0 * pitch - 4.0 * pitch_rate,
            0.0,
        ]);
        let tau = arm.gravity_torques(&m.q) + j.transpose() * wrench;
        m = plant.step(tau.as_slice());
    }
    m
}

#[test]
fn static_contact_force_and_deflection_equal_the_push() {
    let force = 10.0;
    // the explicit spring needs omega_n dt well below 2: 0.25 ms for 1e6 N/m on 0.5 kg
    for (k, dt) in [(1e3, 1e-3), (1e4, 1e-3), (1e5, 1e-3), (1e6, 2.5e-4)] {
        let m = press(k, force, 3.0, dt);
        let deflection_err = (m.body_displacement - force / k) / (force / k);
        let force_err = (m.normal_force - force) / force;
        let sensed_err = (m.sensed_force - force) / force;
        println!(
            "K = {k:e}, dt = {dt:e}: deflection {:.6e} m (F/K {:.6e}, {:+.2e}), force {:.6} N ({:+.2e}), sensed {:+.2e}",
            m.body_displacement,
            force / k,
            deflection_err,
            m.normal_force,
            force_err,
            sensed_err
        );
        assert!(m.in_contact);
        assert!(
            deflection_err.abs() < 5e-3,
            "deflection off by {deflection_err:e}"
        );
        assert!(force_err.abs() < 5e-3, "force off by {force_err:e}");
        assert!(sensed_err.abs() < 5e-3);
        // the wrench is a push along -z on the environment (it is the force on the body)
        assert!(m.wrench_in_world[2] < 0.0 && (m.wrench_in_world[2] + m.normal_force).abs() < 1e-9);
    }
}

/// Damped frequency and damping ratio from a free decay: zero crossings and the
/// logarithmic decrement of successive peaks.
fn fit_decay(x: &[f64], dt: f64) -> (f64, f64) {
    let crossings: Vec<f64> = x
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] > 0.0 && w[1] <= 0.0)
        .map(|(i, w)| (i as f64 + w[0] / (w[0] - w[1])) * dt)
        .collect();
    let n = crossings.len().min(6);
    let period = (crossings[n - 1] - crossings[0]) / (n - 1) as f64;
    let peaks: Vec<f64> = x
        .windows(3)
        .filter(|w| w[1] > w[0] && w[1] >= w[2] && w[1] > 0.0)
        .map(|w| w[1])
        .collect();
    let cycles = (peaks.len() - 1).min(4);
    let delta = (peaks[0] / peaks[cycles]).ln() / cycles as f64;
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    (2.0 * std::f64::consts::PI / period, zeta)
}

/// The free decay of a contact body `(K, C, M, dt)` with outward `normal`, far below the
/// arm held by gravity compensation, released 1 mm deflected: its deflection per step.
fn free_decay(
    arm: &Arm,
    (k, c, mass, dt): (f64, f64, f64, f64),
    normal: [f64; 3],
    steps: usize,
) -> Vec<f64> {
    free_decay_by(arm, (k, c, mass, dt), normal, steps, Integrator::Explicit)
}

/// [`free_decay`] with the contact body integrated by `integrator`.
fn free_decay_by(
    arm: &Arm,
    (k, c, mass, dt): (f64, f64, f64, f64),
    normal: [f64; 3],
    steps: usize,
    integrator: Integrator,
) -> Vec<f64> {
    let mut spec = body_below_tool(arm, &Q0, k, c, 0.2);
    spec.mass = mass;
    spec.normal = normal;
    let physics = PhysicsSpec {
        dt,
        integrator,
        ..PhysicsSpec::default()
    };
    let mut plant = Plant::new(arm, &Q0, &spec, &physics, SensorSpec::default(), 1).unwrap();
    plant.set_body_state(1e-3, 0.0);
    let g = arm.gravity_torques(&Q0);
    (0..steps)
        .map(|_| plant.step(g.as_slice()).body_displacement)
        .collect()
}

#[test]
fn contact_body_oscillates_at_its_natural_frequency_and_damping() {
    let arm = planar3();
    // time steps with omega_n dt <= 0.15; docs/plant.md gives the error at larger steps
    for (k, c, mass, dt) in [
        (1e5_f64, 50.0, 0.5, 2.5e-4),
        (1e4, 10.0, 0.5, 1e-3),
        (1e3, 3.0, 0.5, 1e-3),
        (1e6, 100.0, 2.0, 1e-4),
    ] {
        let wn = (k / mass).sqrt();
        let zeta = c / (2.0 * (k * mass).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let steps = (8.0 * 2.0 * std::f64::consts::PI / wd / dt) as usize;
        let x = free_decay(&arm, (k, c, mass, dt), [0.0, 0.0, 1.0], steps);
        let (w_fit, z_fit) = fit_decay(&x, dt);
        let (ew, ez) = (w_fit / wd - 1.0, z_fit / zeta - 1.0);
        println!("K {k:e} C {c} M {mass} dt {dt:e} (wn dt {:.3}): omega_d {w_fit:.3} vs {wd:.3} ({ew:+.2e}), zeta {z_fit:.5} vs {zeta:.5} ({ez:+.2e})", wn * dt);
        assert!(ew.abs() < 0.02 && ez.abs() < 0.02);
    }
}

/// The recurrence `x+ = a x - b x-` that a free decay obeys, by least squares.
fn recurrence(x: &[f64]) -> (f64, f64) {
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for w in x.windows(3) {
        let (p, q, y) = (w[1], -w[0], w[2]);
        s11 += p * p;
        s12 += p * q;
        s22 += q * q;
        r1 += p * y;
        r2 += q * y;
    }
    let det = s11 * s22 - s12 * s12;
    ((s22 * r1 - s12 * r2) / det, (s11 * r2 - s12 * r1) / det)
}

/// Rapier steps the contact body exactly as each integrator's recurrence says: the
/// trapezoidal rule is the bilinear transform of `M s^2 + C s + K` (stable and, without
/// damping, energy-preserving at any step, its frequency that of
/// `Integrator::frequency_error`), the explicit one symplectic Euler.
#[test]
fn contact_body_steps_by_its_integrator_recurrence() {
    let arm = planar3();
    // omega_n dt from 0.14 to 3.16 (the stiffest body of stiffness_sweep at 1 ms)
    for (k, c, mass, dt) in [
        (1e6_f64, 0.0, 0.1, 1e-3),
        (1e6, 200.0, 0.1, 1e-3),
        (1e5, 50.0, 0.5, 1e-3),
        (1e4, 10.0, 0.5, 1e-3),
        (1e6, 0.0, 0.1, 1e-4),
    ] {
        let (m, h) = (mass / (dt * dt), c / (2.0 * dt));
        let d = m + h + k / 4.0;
        let trapezoidal = ((2.0 * m - k / 2.0) / d, (m - h + k / 4.0) / d);
        let explicit = (2.0 - (k * dt + c) * dt / mass, 1.0 - c * dt / mass);
        let wn_dt = (k / mass).sqrt() * dt;
        for (integrator, (a, b)) in [
            (Integrator::Trapezoidal, trapezoidal),
            (Integrator::Explicit, explicit),
        ] {
            if integrator == Integrator::Explicit && (b + 1.0).abs() <= a.abs() {
                continue; // unstable
            }
            let x = free_decay_by(&arm, (k, c, mass, dt), [0.0, 0.0, 1.0], 400, integrator);
            let (fa, fb) = recurrence(&x);
            println!("{integrator:?} K {k:e} C {c} M {mass} dt {dt:e} (wn dt {wn_dt:.3}): a {fa:.12} vs {a:.12}, b {fb:.12} vs {b:.12}");
            assert!((fa - a).abs() < 1e-9 && (fb - b).abs() < 1e-9);
            if c == 0.0 {
                // |z| = 1, arg z = omega h
                let error = (fa / 2.0).acos() / wn_dt - 1.0;
                let expected = integrator.frequency_error(wn_dt).unwrap();
                assert!((error - expected).abs() < 1e-6, "{error} vs {expected}");
                assert!((fb - 1.0).abs() < 1e-9, "no numerical damping: b = {fb}");
            }
        }
    }
}

/// A contact body whose normal is no world axis slides on a prismatic joint (an axis-aligned
/// one on locked axes): it oscillates the same, at its natural frequency and damping.
#[test]
fn tilted_contact_body_oscillates_like_an_axis_aligned_one() {
    let arm = planar3();
    let (k, c, mass, dt) = (1e5, 50.0, 0.5, 2.5e-4);
    let decay = |normal| free_decay(&arm, (k, c, mass, dt), normal, 4000);
    let tilt = 0.2_f64;
    let aligned = decay([0.0, 0.0, 1.0]);
    let tilted = decay([tilt.sin(), 0.0, tilt.cos()]);
    let wn = (k / mass).sqrt();
    let zeta = c / (2.0 * (k * mass).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    for (name, x) in [("aligned", &aligned), ("tilted", &tilted)] {
        let (w, z) = fit_decay(x, dt);
        println!("{name}: omega_d {w:.3} vs {wd:.3}, zeta {z:.5} vs {zeta:.5}");
        assert!(
            (w / wd - 1.0).abs() < 0.02 && (z / zeta - 1.0).abs() < 0.02,
            "{name}"
        );
    }
    let worst = aligned
        .iter()
        .zip(&tilted)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-3 * 1e-3,
        "the two bodies' deflections differ by {worst:e} m"
    );
}

/// Computed torque from the model, no contact: Rapier's joint accelerations equal the
/// commanded ones.
fn model_and_plant_agree(arm: &Arm, q0: &[f64]) {
    let far = far_body();
    let physics = PhysicsSpec::default();
    let mut plant = Plant::new(arm, q0, &far, &physics, SensorSpec::default(), 1).unwrap();
    let dt = plant.dt();
    let n = arm.dof();
    let mut m = plant.measure();
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for k in 0..1500 {
        let t = k as f64 * dt;
        // a swinging trajectory: each joint a sine about q0
        let qdd_cmd: Vec<f64> = (0..n)
            .map(|i| {
                let w = 2.0 + i as f64;
                let target = q0[i] + 0.4 * (w * t).sin();
                let target_v = 0.4 * w * (w * t).cos();
                let target_a = -0.4 * w * w * (w * t).sin();
                target_a + 40.0 * (target_v - m.qd[i]) + 400.0 * (target - m.q[i])
            })
            .collect();
        let tau =
            arm.mass_matrix(&m.q) * DVector::from_column_slice(&qdd_cmd) + arm.bias(&m.q, &m.qd);
        let next = plant.step(tau.as_slice());
        for ((after, before), cmd) in next.qd.iter().zip(&m.qd).zip(&qdd_cmd) {
            let a = (after - before) / dt;
            worst = worst.max((a - cmd).abs());
            scale = scale.max(cmd.abs());
        }
        m = next;
    }
    println!("{}: worst |qdd_rapier - qdd_cmd| = {worst:.3e} rad/s^2, {:.2e} of the largest command {scale:.2}", arm.name, worst / scale);
    assert!(worst <= 0.01 * scale, "{}: {worst} vs {scale}", arm.name);
}

/// `(q, qd)` after every step.
type States = Vec<(Vec<f64>, Vec<f64>)>;

/// Joint 2 of the planar arm limited to 0.05 rad either way from Q0, gravity compensated,
/// pushed down by 2 N m for 1 s, then up for 1 s (free, it would turn by more than a
/// radian each way). Returns the limits, the time step and `(q, qd)` after every step.
fn push_into_limits(always_on: bool) -> ((f64, f64), f64, States) {
    let mut arm = planar3();
    let (lo, hi) = (Q0[1] - 0.05, Q0[1] + 0.05);
    arm.joints[1].limits = Some((lo, hi));
    let physics = PhysicsSpec::default();
    let mut plant = Plant::new(&arm, &Q0, &far_body(), &physics, SensorSpec::default(), 1).unwrap();
    if always_on {
        plant = plant.with_limits_always_on();
    }
    let dt = plant.dt();
    let steps = (1.0 / dt).round() as usize;
    let mut m = plant.measure();
    let mut states = Vec::with_capacity(2 * steps);
    for k in 0..2 * steps {
        let mut tau = arm.gravity_torques(&m.q);
        tau[1] += if k < steps { 2.0 } else { -2.0 };
        m = plant.step(tau.as_slice());
        states.push((m.q.clone(), m.qd.clone()));
    }
    ((lo, hi), dt, states)
}

#[test]
fn a_joint_stops_at_its_limits_and_moves_freely_between_them() {
    let ((lo, hi), dt, states) = push_into_limits(false);
    let q2 = |k: usize| states[k].0[1];
    let q_max = (0..states.len()).map(q2).fold(f64::MIN, f64::max);
    let q_min = (0..states.len()).map(q2).fold(f64::MAX, f64::min);
    let speed = states.iter().map(|s| s.1[1].abs()).fold(0.0, f64::max);
    let (at_hi, at_lo) = (q2(states.len() / 2 - 1), q2(states.len() - 1));
    println!(
        "limits [{lo:.4}, {hi:.4}]: q2 max {q_max:.6} (at 1 s {at_hi:.6}), min {q_min:.6} \
         (at 2 s {at_lo:.6}), fastest {speed:.3} rad/s"
    );
    // Rapier's limit acts from the step after the joint passes it: the joint overshoots
    // by at most the travel of the step it passes in and of the one in which the
    // constraint stops it, then the constraint's error correction pushes it back
    assert!(
        speed > 0.5,
        "the joint hits its limits at speed ({speed} rad/s)"
    );
    for (q, limit) in [(q_max, hi), (q_min, lo)] {
        let overshoot = (q - limit).abs();
        assert!(
            overshoot <= 2.0 * speed * dt,
            "overshoot {overshoot:.3e} rad, two steps at {speed:.3} rad/s: {:.3e}",
            2.0 * speed * dt
        );
    }
    for (q, limit) in [(at_hi, hi), (at_lo, lo)] {
        assert!(
            (q - limit).abs() < 1e-6,
            "resting {:.3e} rad off the limit",
            q - limit
        );
    }
}

#[test]
fn switching_limit_constraints_on_only_past_the_limits_changes_nothing() {
    // the plant builds a limit constraint only once its joint is past the limit; Rapier
    // builds them all every step, idle (zero impulse bounds) inside the limits
    let (_, _, switched) = push_into_limits(false);
    let (_, _, always) = push_into_limits(true);
    let bits = |s: &States| -> Vec<u64> {
        s.iter()
            .flat_map(|(q, qd)| q.iter().chain(qd))
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&switched), bits(&always), "bit-identical trajectories");
}

#[test]
fn model_and_plant_agree_on_joint_accelerations() {
    model_and_plant_agree(&planar3(), &Q0);
    model_and_plant_agree(
        &ur5e(),
        &[0.0, -1.2, 1.5, -1.9, -std::f64::consts::FRAC_PI_2, 0.0],
    );
}

fn trajectory() -> Vec<(Vec<f64>, f64)> {
    let arm = planar3();
    let spec = body_below_tool(&arm, &Q0, 1e5, 50.0, 0.002);
    let sensor = SensorSpec {
        noise_std: 0.05,
        bias: 0.0,
        cutoff_hz: Some(200.0),
    };
    let mut plant = Plant::new(&arm, &Q0, &spec, &PhysicsSpec::default(), sensor, 99).unwrap();
    let mut m = plant.measure();
    let mut out = Vec::new();
    let x_target = arm.frames(&Q0).world_from_tool.translation.x;
    for _ in 0..800 {
        let j = arm.jacobian(&m.q);
        let x = m.world_from_tool.translation.x;
        let w = DVector::from_column_slice(&[
            400.0 * (x_target - x) - 40.0 * m.tool_twist[0],
            0.0,
            -10.0,
            0.0,
            -4.0 * m.tool_twist[4],
            0.0,
        ]);
        let tau =
            arm.gravity_torques(&m.q) + j.transpose() * w - DVector::from_column_slice(&m.qd) * 2.0;
        m = plant.step(tau.as_slice());
        out.push((m.q.clone(), m.sensed_force));
    }
    out
}

#[test]
fn same_inputs_give_bit_identical_trajectories_across_runs_and_threads() {
    let a = trajectory();
    let b = trajectory();
    assert!(a.iter().any(|(_, f)| *f > 1.0), "the run made contact");
    let bits = |t: &[(Vec<f64>, f64)]| -> Vec<u64> {
        t.iter()
            .flat_map(|(q, f)| q.iter().chain(std::iter::once(f)).map(|x| x.to_bits()))
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    let threads: Vec<_> = (0..2).map(|_| std::thread::spawn(trajectory)).collect();
    for t in threads {
        assert_eq!(bits(&t.join().unwrap()), bits(&a));
    }
}

#[test]
fn bad_plant_parameters_are_errors() {
    let arm = planar3();
    let mut spec = body_below_tool(&arm, &Q0, 1e5, 50.0, 0.001);
    spec.stiffness = -1.0;
    assert!(Plant::new(
        &arm,
        &Q0,
        &spec,
        &PhysicsSpec::default(),
        SensorSpec::default(),
        1
    )
    .is_err());
    // 1e7 N/m at 1 ms: the explicit step is unstable, the trapezoidal one is not
    let stiff = body_below_tool(&arm, &Q0, 1e7, 50.0, 0.001);
    let build = |integrator| {
        let physics = PhysicsSpec {
            integrator,
            ..PhysicsSpec::default()
        };
        Plant::new(&arm, &Q0, &stiff, &physics, SensorSpec::default(), 1)
    };
    assert!(build(Integrator::Trapezoidal).is_ok());
    let e = build(Integrator::Explicit).err().unwrap();
    assert!(
        e.to_string().contains("too large for the contact body"),
        "{e}"
    );
    let spec = body_below_tool(&arm, &Q0, 1e5, 50.0, 0.001);
    assert!(Plant::new(
        &arm,
        &[0.0; 2],
        &spec,
        &PhysicsSpec::default(),
        SensorSpec::default(),
        1
    )
    .is_err());
    // a tool body with no collision shape at all (neither the tool link nor its body's)
    let no_tool_shape = Arm::from_urdf_str(
        r#"<robot name="bare">
  <link name="base"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
</robot>"#,
        None,
        "bare.urdf",
    )
    .unwrap();
    let e = Plant::new(
        &no_tool_shape,
        &[0.0],
        &spec,
        &PhysicsSpec::default(),
        SensorSpec::default(),
        1,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("has a collision shape"), "{e}");
}

/// A cube of side `side` centred on the origin: 8 vertices, 12 outward triangles.
fn cube(side: f64) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let h = side / 2.0;
    let v = (0..8)
        .map(|i| {
            let c = |bit: usize| if i & bit != 0 { h } else { -h };
            [c(1), c(2), c(4)]
        })
        .collect();
    let t = vec![
        [0, 2, 1],
        [1, 2, 3], // z-
        [4, 5, 6],
        [5, 7, 6], // z+
        [0, 1, 4],
        [1, 5, 4], // y-
        [2, 6, 3],
        [3, 6, 7], // y+
        [0, 4, 2],
        [2, 4, 6], // x-
        [1, 3, 5],
        [3, 7, 5], // x+
    ];
    (v, t)
}

/// The cube as a binary STL, an OBJ and a COLLADA file in `dir`.
fn write_meshes(dir: &Path, side: f64) -> [std::path::PathBuf; 3] {
    let (v, t) = cube(side);
    let mut stl = vec![0u8; 80];
    stl.extend((t.len() as u32).to_le_bytes());
    for tri in &t {
        stl.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
        for &i in tri {
            stl.extend(v[i].iter().flat_map(|&x| (x as f32).to_le_bytes()));
        }
        stl.extend(0u16.to_le_bytes());
    }
    let mut obj = String::new();
    v.iter()
        .for_each(|p| obj += &format!("v {} {} {}\n", p[0], p[1], p[2]));
    t.iter()
        .for_each(|f| obj += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1));
    let floats: Vec<String> = v.iter().flatten().map(|x| x.to_string()).collect();
    let indices: Vec<String> = t.iter().flatten().map(|i| i.to_string()).collect();
    let dae = format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="cube" name="cube"><mesh>
      <source id="cube-positions">
        <float_array id="cube-positions-array" count="{n}">{floats}</float_array>
        <technique_common><accessor source="#cube-positions-array" count="8" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common>
      </source>
      <vertices id="cube-vertices"><input semantic="POSITION" source="#cube-positions"/></vertices>
      <triangles count="12"><input semantic="VERTEX" source="#cube-vertices" offset="0"/><p>{indices}</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="cube-node">
    <instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"##,
        n = floats.len(),
        floats = floats.join(" "),
        indices = indices.join(" ")
    );
    let files = [
        dir.join("tool.stl"),
        dir.join("tool.obj"),
        dir.join("tool.dae"),
    ];
    std::fs::write(&files[0], stl).unwrap();
    std::fs::write(&files[1], obj).unwrap();
    std::fs::write(&files[2], dae).unwrap();
    files
}

/// The planar arm with its tool sphere replaced by the mesh at `uri`, scaled by 1/2.
fn planar3_with_tool_mesh(dir: &Path, uri: &str, packages: &[std::path::PathBuf]) -> Arm {
    let text = std::fs::read_to_string("assets/planar3.urdf").unwrap();
    let sphere = r#"<link name="ee">
    <collision>
      <geometry><sphere radius="0.02"/></geometry>"#;
    assert!(text.contains(sphere));
    let mesh = format!(
        "<link name=\"ee\">\n    <collision>\n      <geometry><mesh filename=\"{uri}\" scale=\"0.5 0.5 0.5\"/></geometry>"
    );
    let urdf = dir.join("arm.urdf");
    std::fs::write(&urdf, text.replace(sphere, &mesh)).unwrap();
    Arm::from_urdf_file_with(&urdf, None, &Default::default(), packages).unwrap()
}

/// A tool whose collision shape is an STL, OBJ or COLLADA mesh (relative path, or
/// `package://` through a package folder), scaled: its extents are the scaled mesh's, and
/// pressing with it on the contact body gives the static force and deflection of
/// primitives, with the contact on the mesh's face.
#[test]
fn mesh_tools_load_scaled_and_press_like_primitives() {
    let dir = tempfile::tempdir().unwrap();
    let pkg = dir.path().join("share").join("my_robot").join("meshes");
    std::fs::create_dir_all(&pkg).unwrap();
    let files = write_meshes(&pkg, 0.04);
    let packages = [dir.path().join("share")];
    let uris = [
        "package://my_robot/meshes/tool.stl".to_string(),
        "share/my_robot/meshes/tool.obj".to_string(),
        format!("file://{}", files[2].display()),
    ];
    let (k, force) = (1e5, 10.0);
    for uri in &uris {
        let arm = planar3_with_tool_mesh(dir.path(), uri, &packages);
        let tool = arm.tool.body.unwrap();
        let shape = &arm.joints[tool].shapes.last().unwrap();
        assert!(matches!(shape.shape, Shape::Mesh(_)), "{uri}");
        // extents: the 0.04 m cube at half scale, about the tool frame
        let tool_origin = arm.tool.body_from_tool.translation.vector;
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            for d in [axis, -axis] {
                let reach = (shape.support(&d).coords - tool_origin).dot(&d);
                assert!(
                    (reach - 0.01).abs() < 1e-9,
                    "{uri}: reach {reach} along {d:?}"
                );
            }
        }
        // the surface 1 mm below the cube's lowest face
        let world_from_body = arm.frames(&Q0).world_from_body[tool];
        let down = world_from_body.rotation.inverse() * -Vector3::z();
        let lowest = world_from_body * shape.support(&down);
        let mut spec = body_below_tool(&arm, &Q0, k, 2.0 * 0.7 * (k * 0.5f64).sqrt(), 0.0);
        spec.surface_point[2] = lowest.z - 0.001;
        // the parry shape the plant built spans the same 0.02 m cube around the tool
        let physics = PhysicsSpec::default();
        let plant = Plant::new(&arm, &Q0, &spec, &physics, SensorSpec::default(), 1).unwrap();
        let (lo, hi) = plant.tool_extents();
        let centre = (world_from_body * arm.tool.body_from_tool)
            .translation
            .vector;
        for k in 0..3 {
            let (a, b) = (lo[k] - centre[k], hi[k] - centre[k]);
            assert!(
                (a + 0.01).abs() < 1e-6 && (b - 0.01).abs() < 1e-6,
                "{uri}: axis {k}: [{a}, {b}]"
            );
        }
        let m = press_on(&arm, &spec, force, 3.0, 1e-3);
        let deflection_err = (m.body_displacement - force / k) / (force / k);
        let force_err = (m.normal_force - force) / force;
        println!(
            "{uri}: deflection {:+.2e}, force {:+.2e} relative",
            deflection_err, force_err
        );
        assert!(m.in_contact, "{uri}");
        assert!(
            deflection_err.abs() < 5e-3 && force_err.abs() < 5e-3,
            "{uri}"
        );
        // the contact is on the cube's bottom face, on the deflected surface
        let p = m.contact_point.expect("a contact point");
        let centre = (world_from_body * arm.tool.body_from_tool)
            .translation
            .vector;
        let surface_z = spec.surface_point[2] - m.body_displacement;
        println!("{uri}: contact at {p:?}, surface z {surface_z:.6}, tool centre {centre:?}");
        assert!((p.z - surface_z).abs() < 1e-4, "{uri}: contact z {}", p.z);
        assert!((p.x - centre.x).abs() <= 0.01 + 1e-6 && (p.y - centre.y).abs() <= 0.01 + 1e-6);
    }
}

/// planar3 with `edit` applied to its URDF text.
fn planar3_edited(edit: impl Fn(String) -> String) -> Arm {
    let text = edit(std::fs::read_to_string("assets/planar3.urdf").unwrap());
    Arm::from_urdf_str(&text, None, "planar3-edited.urdf").unwrap()
}

/// One step from rest at `Q0` with the joint torques `command`, with the actuators as
/// `actuators` says: the measurement and the joint accelerations.
fn one_step(
    arm: &Arm,
    command: &[f64],
    actuators: Actuators,
) -> (testbench::sim::Measurement, Vec<f64>) {
    let physics = PhysicsSpec {
        actuators,
        ..PhysicsSpec::default()
    };
    let mut plant = Plant::new(arm, &Q0, &far_body(), &physics, SensorSpec::default(), 1).unwrap();
    let m = plant.step(command);
    let qdd = m.qd.iter().map(|v| v / plant.dt()).collect();
    (m, qdd)
}

/// The motor saturates at `<limit effort>`, the command does not: the model's gravity
/// compensation asks joint 1 for more than its 5 N m, the plant applies 5 N m, and the
/// arm accelerates as `M^-1 (tau_applied - g)` says, not as the command would have it.
#[test]
fn the_plant_cuts_torques_at_the_effort_limit_and_the_command_is_not_cut() {
    let arm = planar3_edited(|t| t.replacen(r#"effort="1000""#, r#"effort="5""#, 1));
    assert_eq!(arm.joints[0].effort, Some(5.0));
    let command = arm.gravity_torques(&Q0);
    assert!(
        command[0].abs() > 5.0,
        "gravity asks {} N m of joint 1",
        command[0]
    );
    let (m, qdd) = one_step(&arm, command.as_slice(), Actuators::default());
    assert!(m.saturated);
    assert_eq!(m.applied_torque[0], 5.0 * command[0].signum());
    assert_eq!(&m.applied_torque[1..], &command.as_slice()[1..]);
    let g = arm.gravity_torques(&Q0);
    let expected = arm
        .mass_matrix(&Q0)
        .lu()
        .solve(&(DVector::from_vec(m.applied_torque.clone()) - &g))
        .unwrap();
    let worst = qdd
        .iter()
        .zip(expected.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("qdd {qdd:?} against M^-1 (tau_applied - g) {expected:?}: {worst:.2e} rad/s^2");
    assert!(worst < 0.01 * expected.amax(), "{worst}");
    // switched off, the plant applies the command and gravity is compensated
    let off = Actuators {
        effort: false,
        ..Actuators::default()
    };
    let (m, qdd) = one_step(&arm, command.as_slice(), off);
    assert!(!m.saturated && m.applied_torque == command.as_slice());
    assert!(
        qdd.iter().all(|a| a.abs() < 1e-3 * expected.amax()),
        "{qdd:?}"
    );
}

/// `<dynamics friction>` holds a joint against torques within it and gives way beyond.
#[test]
fn coulomb_friction_holds_the_joint_within_its_bound_and_slips_beyond() {
    let arm = planar3_edited(|t| {
        t.replace(
            "<joint name=\"j3\" type=\"revolute\">",
            "<joint name=\"j3\" type=\"revolute\">\n    <dynamics friction=\"3.0\"/>",
        )
    });
    assert_eq!(arm.joints[2].friction, 3.0);
    let speed_after = |extra: f64, actuators: Actuators| {
        let physics = PhysicsSpec {
            actuators,
            ..PhysicsSpec::default()
        };
        let mut plant =
            Plant::new(&arm, &Q0, &far_body(), &physics, SensorSpec::default(), 1).unwrap();
        let mut m = plant.measure();
        for _ in 0..200 {
            let mut tau = arm.gravity_torques(&m.q);
            tau[2] += extra;
            m = plant.step(tau.as_slice());
        }
        m.qd[2]
    };
    let on = Actuators::default();
    let off = Actuators {
        friction: false,
        ..on
    };
    let (held, slipped, free) = (
        speed_after(2.0, on),
        speed_after(5.0, on),
        speed_after(2.0, off),
    );
    println!("joint 3 after 0.2 s: {held:.2e} rad/s (2 N m), {slipped:.3} rad/s (5 N m), {free:.3} rad/s (2 N m, no friction)");
    assert!(
        held.abs() < 1e-6,
        "2 N m within the 3 N m of friction moved it: {held}"
    );
    assert!(slipped > 0.1 && free > 0.1);
    // beyond the bound, the net 2 N m accelerates it as the free joint's 2 N m does
    assert!((slipped / free - 1.0).abs() < 0.05, "{slipped} vs {free}");
}
