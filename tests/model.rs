//! The arm model against independent computations: textbook closed forms, finite
//! differences, the RNEA/CRBA identity, and energy conservation.

use nalgebra::{DVector, Vector3};
use std::path::Path;
use testbench::model::{Arm, ModelError};

fn planar3() -> Arm {
    Arm::from_urdf_file(Path::new("assets/planar3.urdf"), None).unwrap()
}
fn ur5e() -> Arm {
    Arm::from_urdf_file(Path::new("assets/ur5e_like.urdf"), None).unwrap()
}

/// Deterministic pseudo-random numbers in [-1, 1] (no dependency needed for tests).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn random_states(arm: &Arm, n: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut seed = 42;
    (0..n)
        .map(|_| {
            let mut v = || {
                (0..arm.dof())
                    .map(|_| 2.0 * lcg(&mut seed))
                    .collect::<Vec<_>>()
            };
            (v(), v(), v())
        })
        .collect()
}

#[test]
fn bundled_arms_load_with_their_tool_frames() {
    let a = planar3();
    assert_eq!(a.dof(), 3);
    assert_eq!(a.tool.link, "ee");
    assert!((a.moving_mass() - 6.0).abs() < 1e-12);
    // start pose of the MuJoCo task: ee at (0.630779, 0, 0.404877)
    let q = [-0.3, 1.2, std::f64::consts::FRAC_PI_2 - 0.9];
    let p = a.frames(&q).world_from_tool.translation.vector;
    assert!(
        (p - Vector3::new(0.630779, 0.0, 0.404877)).norm() < 1e-6,
        "{p}"
    );
    let u = ur5e();
    assert_eq!(u.dof(), 6);
    assert_eq!(u.tool.link, "tcp");
    assert!((u.moving_mass() - 17.7).abs() < 1e-9);
    // UR zero pose: the flange is at x = a2 + a3, y = -(d4 + d6 + probe), z = d1 - d5
    let p = u.frames(&[0.0; 6]).world_from_tool.translation.vector;
    let want = Vector3::new(-0.425 - 0.3922, -(0.1333 + 0.0996 + 0.05), 0.1625 - 0.0997);
    assert!((p - want).norm() < 1e-9, "{p} vs {want}");
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for arm in [planar3(), ur5e()] {
        for (q, _, _) in random_states(&arm, 20) {
            let m = arm.mass_matrix(&q);
            assert!((&m - m.transpose()).abs().max() < 1e-14);
            assert!(m.clone().cholesky().is_some(), "{m}");
        }
    }
}

#[test]
fn rnea_equals_mass_matrix_times_qdd_plus_bias() {
    for arm in [planar3(), ur5e()] {
        for (q, qd, qdd) in random_states(&arm, 20) {
            let lhs = arm.inverse_dynamics(&q, &qd, &qdd);
            let rhs = arm.mass_matrix(&q) * DVector::from_column_slice(&qdd) + arm.bias(&q, &qd);
            assert!((&lhs - &rhs).abs().max() < 1e-12 * lhs.abs().max().max(1.0));
        }
    }
}

#[test]
fn jacobian_matches_finite_differences_of_forward_kinematics() {
    for arm in [planar3(), ur5e()] {
        for (q, _, _) in random_states(&arm, 10) {
            let j = arm.jacobian(&q);
            let h = 1e-6;
            for i in 0..arm.dof() {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[i] += h;
                qm[i] -= h;
                let (tp, tm) = (
                    arm.frames(&qp).world_from_tool,
                    arm.frames(&qm).world_from_tool,
                );
                let lin = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                let ang = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
                for k in 0..3 {
                    assert!((j[(k, i)] - lin[k]).abs() < 1e-8, "lin {k},{i}");
                    assert!((j[(k + 3, i)] - ang[k]).abs() < 1e-8, "ang {k},{i}");
                }
            }
        }
    }
}

#[test]
fn jdot_qdot_matches_finite_differences() {
    for arm in [planar3(), ur5e()] {
        for (q, qd, _) in random_states(&arm, 10) {
            let h = 1e-6;
            let step = |s: f64| {
                q.iter()
                    .zip(&qd)
                    .map(|(a, b)| a + s * b)
                    .collect::<Vec<_>>()
            };
            let qdv = DVector::from_column_slice(&qd);
            let fd = (arm.jacobian(&step(h)) * &qdv - arm.jacobian(&step(-h)) * &qdv) / (2.0 * h);
            let jd = arm.jacobian_dot_qdot(&q, &qd);
            for k in 0..6 {
                assert!(
                    (fd[k] - jd[k]).abs() < 1e-6 * (1.0 + jd[k].abs()),
                    "{k}: {} vs {}",
                    fd[k],
                    jd[k]
                );
            }
        }
    }
}

fn energy(arm: &Arm, q: &[f64], qd: &[f64]) -> f64 {
    let qdv = DVector::from_column_slice(qd);
    let kinetic = 0.5 * (qdv.transpose() * arm.mass_matrix(q) * &qdv)[0];
    let frames = arm.frames(q);
    let potential: f64 = arm
        .joints
        .iter()
        .zip(&frames.world_from_body)
        .map(|(j, pose)| -j.inertia.mass * arm.gravity.dot(&(pose * j.inertia.com).coords))
        .sum();
    kinetic + potential
}

#[test]
fn free_swing_conserves_energy() {
    for arm in [planar3(), ur5e()] {
        let n = arm.dof();
        let accel = |q: &[f64], qd: &[f64]| -> Vec<f64> {
            let m = arm.mass_matrix(q);
            let rhs = -arm.bias(q, qd);
            m.lu().solve(&rhs).unwrap().iter().copied().collect()
        };
        let mut q: Vec<f64> = (0..n).map(|i| 0.3 + 0.2 * i as f64).collect();
        let mut qd = vec![0.0; n];
        let e0 = energy(&arm, &q, &qd);
        let h = 1e-4;
        for _ in 0..10_000 {
            // classic RK4 on (q, qd)
            let add = |a: &[f64], b: &[f64], s: f64| {
                a.iter().zip(b).map(|(x, y)| x + s * y).collect::<Vec<_>>()
            };
            let k1q = qd.clone();
            let k1v = accel(&q, &qd);
            let k2q = add(&qd, &k1v, h / 2.0);
            let k2v = accel(&add(&q, &k1q, h / 2.0), &k2q);
            let k3q = add(&qd, &k2v, h / 2.0);
            let k3v = accel(&add(&q, &k2q, h / 2.0), &k3q);
            let k4q = add(&qd, &k3v, h);
            let k4v = accel(&add(&q, &k3q, h), &k4q);
            for i in 0..n {
                q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
                qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
        let e1 = energy(&arm, &q, &qd);
        let scale = arm.moving_mass() * 9.81 * 1.0;
        println!("{}: energy {e0} -> {e1}", arm.name);
        assert!((e1 - e0).abs() < 1e-8 * scale, "{e0} vs {e1}");
        assert!(qd.iter().any(|v| v.abs() > 0.5), "it did swing");
    }
}

const TWO_LINK: &str = r#"<robot name="two">
  <link name="base"/>
  <joint name="a" type="continuous"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/></joint>
  <link name="l1"><inertial><origin xyz="0.3 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.07"/></inertial></link>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
</robot>"#;

#[test]
fn two_link_planar_arm_matches_the_textbook() {
    // Arm in the x-y plane, joints about z, gravity along -y (rotate the base's gravity).
    let mut arm = Arm::from_urdf_str(TWO_LINK, None, "two.urdf").unwrap();
    arm.gravity = Vector3::new(0.0, -9.81, 0.0);
    let (m1, m2, l1, lc1, lc2, i1, i2, g) = (2.0, 1.5, 0.5, 0.3, 0.2, 0.07, 0.04, 9.81);
    let mut seed = 7;
    for _ in 0..10 {
        let q = [2.0 * lcg(&mut seed), 2.0 * lcg(&mut seed)];
        let qd = [lcg(&mut seed), lcg(&mut seed)];
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2;
        let m = arm.mass_matrix(&q);
        assert!(
            (m[(0, 0)] - m11).abs() < 1e-12
                && (m[(0, 1)] - m12).abs() < 1e-12
                && (m[(1, 1)] - m22).abs() < 1e-12
        );
        let hh = -m2 * l1 * lc2 * s2;
        let coriolis = [
            hh * qd[1] * qd[1] + 2.0 * hh * qd[0] * qd[1],
            -hh * qd[0] * qd[0],
        ];
        let gravity = [
            (m1 * lc1 + m2 * l1) * g * q[0].cos() + m2 * lc2 * g * (q[0] + q[1]).cos(),
            m2 * lc2 * g * (q[0] + q[1]).cos(),
        ];
        let v = arm.bias(&q, &qd);
        for i in 0..2 {
            assert!(
                (v[i] - coriolis[i] - gravity[i]).abs() < 1e-12,
                "{i}: {} vs {}",
                v[i],
                coriolis[i] + gravity[i]
            );
        }
    }
}

fn err(urdf: &str, tool: Option<&str>) -> String {
    match Arm::from_urdf_str(urdf, tool, "x.urdf") {
        Err(ModelError::Unsupported { message, .. })
        | Err(ModelError::Read { message, .. })
        | Err(ModelError::Locked { message, .. }) => message,
        Err(e @ ModelError::UnknownTool { .. }) => e.to_string(),
        Ok(_) => panic!("accepted: {urdf}"),
    }
}

#[test]
fn unsupported_urdfs_are_named_errors() {
    let floating = TWO_LINK.replace(
        r#"name="a" type="continuous""#,
        r#"name="a" type="floating""#,
    );
    assert!(err(&floating, None).contains("joint 'a'"));
    let massless = TWO_LINK.replace(r#"<mass value="1.5"/>"#, r#"<mass value="0"/>"#);
    assert!(
        err(&massless, None).contains("joint 'b'"),
        "{}",
        err(&massless, None)
    );
    let loop_ = TWO_LINK.replace(
        "</robot>",
        r#"<joint name="c" type="fixed"><parent link="base"/><child link="l2"/></joint></robot>"#,
    );
    assert!(err(&loop_, None).contains("closed kinematic loops"));
    // a link that is its own parent, and a cycle off the tree: named, before any
    // traversal (either once grew without bound)
    let inert = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let own_parent = TWO_LINK.replace(
        "</robot>",
        &format!(r#"<link name="l3">{inert}</link><joint name="c" type="fixed"><parent link="l3"/><child link="l3"/></joint></robot>"#),
    );
    let e = err(&own_parent, None);
    assert!(
        e.contains("joint 'c' has link 'l3' as both its parent and its child"),
        "{e}"
    );
    let cycle = TWO_LINK.replace(
        "</robot>",
        &format!(
            r#"<link name="l3">{inert}</link><link name="l4">{inert}</link>
               <joint name="c" type="fixed"><parent link="l3"/><child link="l4"/></joint>
               <joint name="d" type="fixed"><parent link="l4"/><child link="l3"/></joint></robot>"#
        ),
    );
    let e = err(&cycle, None);
    assert!(e.contains("joints c -> d form a cycle"), "{e}");
    for tool in [None, Some("l2"), Some("l3")] {
        assert!(err(&cycle, tool).contains("form a cycle"), "{tool:?}");
    }
    assert!(err(TWO_LINK, Some("hand")).contains("no link named 'hand'"));
    let branch = TWO_LINK.replace(
        "</robot>",
        r#"<link name="l3"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
           <joint name="d" type="revolute"><parent link="l1"/><child link="l3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    );
    assert!(err(&branch, None).contains("several children"));
    // a mimic joint on the chain to the tool is an error
    let on_path = branch.replace(
        r#"<axis xyz="0 0 1"/><limit lower="-3""#,
        r#"<axis xyz="0 0 1"/><mimic joint="a"/><limit lower="-3""#,
    );
    let e = err(&on_path, Some("l2"));
    assert!(e.contains("joint 'b' is a mimic joint on the chain"), "{e}");
    assert!(err("<robot", None).contains("not a valid URDF"));
}

#[test]
fn fixed_frames_and_sensor_links_are_folded_into_their_body() {
    let with_frames = TWO_LINK.replace(
        "</robot>",
        r#"<joint name="f" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0.4 0 0" rpy="0 0 1.0"/></joint>
           <link name="flange"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
           <joint name="t" type="fixed"><parent link="flange"/><child link="tip"/><origin xyz="0.05 0 0"/></joint>
           <link name="tip"/></robot>"#,
    );
    let arm = Arm::from_urdf_str(&with_frames, None, "x.urdf").unwrap();
    assert_eq!(arm.dof(), 2);
    assert_eq!(arm.tool.link, "tip");
    assert!((arm.joints[1].inertia.mass - 2.0).abs() < 1e-12);
    // the tip is 0.4 along l2's x, then 0.05 along the flange's x (turned by 1 rad)
    let p = arm.frames(&[0.0, 0.0]).world_from_tool.translation.vector;
    let want = Vector3::new(0.5 + 0.4 + 0.05 * 1f64.cos(), 0.05 * 1f64.sin(), 0.0);
    assert!((p - want).norm() < 1e-12);
}

/// The bundled arms use only standard URDF elements, so ROS, urdfdom and Pinocchio open
/// them: each capsule is a cylinder with a sphere at either end.
#[test]
fn bundled_urdfs_are_standard_and_capsules_still_load() {
    for path in ["assets/planar3.urdf", "assets/ur5e_like.urdf"] {
        let text = std::fs::read_to_string(path).unwrap();
        assert!(!text.contains("<capsule"), "{path} uses <capsule>");
    }
    let arm = planar3();
    let link1 = &arm.joints[0];
    let kinds: Vec<&str> = link1
        .shapes
        .iter()
        .map(|s| match s.shape {
            testbench::model::Shape::Cylinder { .. } => "cylinder",
            testbench::model::Shape::Sphere { .. } => "sphere",
            _ => "other",
        })
        .collect();
    assert_eq!(kinds, ["cylinder", "sphere", "sphere"]);
    // a description that still uses <capsule> (an extension urdf-rs reads) loads
    let text = std::fs::read_to_string("assets/planar3.urdf")
        .unwrap()
        .replacen(
            r#"<geometry><cylinder radius="0.03" length="0.4"/></geometry>"#,
            r#"<geometry><capsule radius="0.03" length="0.4"/></geometry>"#,
            1,
        );
    let arm = Arm::from_urdf_str(&text, None, "capsule test").unwrap();
    assert!(matches!(
        arm.joints[0].shapes[0].shape,
        testbench::model::Shape::Capsule { radius, length } if radius == 0.03 && length == 0.4
    ));
}

/// Grippers and fingers off the chain to the tool are locked at 0 and folded into the body
/// they hang from, mimic joints among them: the arm's mass matrix, bias and Jacobian are
/// those of the same URDF with those joints written as fixed.
#[test]
fn joints_off_the_tool_chain_are_locked_and_folded() {
    let finger = |name: &str, y: f64, mimic: &str| {
        format!(
            r#"<joint name="{name}" type="prismatic"><parent link="l2"/><child link="{name}_link"/>
                 <origin xyz="0.3 {y} 0"/><axis xyz="0 1 0"/>{mimic}<limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
               <link name="{name}_link"><inertial><origin xyz="0.02 0 0"/><mass value="0.1"/>
                 <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>"#
        )
    };
    let hand = format!(
        r#"<joint name="tcp" type="fixed"><parent link="l2"/><child link="tcp"/><origin xyz="0.35 0 0"/></joint>
           <link name="tcp"/>{}{}</robot>"#,
        finger("finger1", 0.02, ""),
        finger("finger2", -0.02, r#"<mimic joint="finger1"/>"#)
    );
    let gripper = TWO_LINK.replace("</robot>", &hand);
    let arm = Arm::from_urdf_str(&gripper, Some("tcp"), "gripper.urdf").unwrap();
    assert_eq!(arm.dof(), 2);
    let names: Vec<&String> = arm.locked.keys().collect();
    assert_eq!(names, ["finger1", "finger2"]);
    assert!(arm.locked.values().all(|&v| v == 0.0));
    let fixed = gripper.replace(r#"type="prismatic""#, r#"type="fixed""#);
    let reference = Arm::from_urdf_str(&fixed, Some("tcp"), "fixed.urdf").unwrap();
    assert!(reference.locked.is_empty());
    assert!(
        (arm.moving_mass() - 3.7).abs() < 1e-12,
        "{}",
        arm.moving_mass()
    );
    let (q, qd) = ([0.4, -0.7], [0.3, 0.9]);
    let (a, b) = (arm.frames(&q), reference.frames(&q));
    assert_eq!(a.world_from_tool, b.world_from_tool);
    assert_eq!(arm.mass_matrix(&q), reference.mass_matrix(&q));
    assert_eq!(arm.bias(&q, &qd), reference.bias(&q, &qd));
    assert_eq!(arm.jacobian(&q), reference.jacobian(&q));
}

/// A locked joint can be given a position: the fingers opened by 0.03 m (finger2 follows
/// finger1 by its mimic) are the same arm as fixed fingers 0.03 m further out along y.
#[test]
fn locked_joints_take_the_positions_given() {
    let finger = |name: &str, y: f64, kind: &str, mimic: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="l2"/><child link="{name}_link"/>
                 <origin xyz="0.3 {y} 0"/><axis xyz="0 1 0"/>{mimic}<limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
               <link name="{name}_link"><inertial><origin xyz="0.02 0 0"/><mass value="0.1"/>
                 <inertia ixx="1e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="3e-4"/></inertial></link>"#
        )
    };
    let hand = |f1: String, f2: String| {
        TWO_LINK.replace(
            "</robot>",
            &format!(
                r#"<joint name="tcp" type="fixed"><parent link="l2"/><child link="tcp"/><origin xyz="0.35 0 0"/></joint>
                   <link name="tcp"/>{f1}{f2}</robot>"#
            ),
        )
    };
    let mimic = r#"<mimic joint="finger1"/>"#;
    let gripper = hand(
        finger("finger1", 0.02, "prismatic", ""),
        finger("finger2", -0.02, "prismatic", mimic),
    );
    let open: std::collections::BTreeMap<String, f64> = [("finger1".to_string(), 0.03)].into();
    let arm = Arm::from_urdf_str_locked(&gripper, Some("tcp"), &open, "gripper.urdf").unwrap();
    assert_eq!(arm.locked["finger2"], 0.03, "the mimic follows its master");
    let fixed = hand(
        finger("finger1", 0.05, "fixed", ""),
        finger("finger2", 0.01, "fixed", ""),
    );
    let reference = Arm::from_urdf_str(&fixed, Some("tcp"), "fixed.urdf").unwrap();
    let (q, qd) = ([0.4, -0.7], [0.3, 0.9]);
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(close(
        arm.mass_matrix(&q).as_slice(),
        reference.mass_matrix(&q).as_slice()
    ));
    assert!(close(
        arm.bias(&q, &qd).as_slice(),
        reference.bias(&q, &qd).as_slice()
    ));
    // without the position the fingers are closed, and the arm differs
    let closed = Arm::from_urdf_str(&gripper, Some("tcp"), "gripper.urdf").unwrap();
    assert!(!close(
        closed.mass_matrix(&q).as_slice(),
        reference.mass_matrix(&q).as_slice()
    ));
    // a position outside the limits, or for a joint that is not locked, is an error
    for (joint, v, says) in [
        ("finger1", 0.05, "outside its limits"),
        ("b", 0.1, "not a movable joint off the chain"),
    ] {
        let bad: std::collections::BTreeMap<String, f64> = [(joint.to_string(), v)].into();
        let e = Arm::from_urdf_str_locked(&gripper, Some("tcp"), &bad, "g.urdf").unwrap_err();
        assert!(e.to_string().contains(says), "{e}");
    }
}

/// The apparent mass of a point against the hand-derived value: one revolute joint about
/// y at the origin, a 2 kg link whose centre is 0.5 m out with `iyy = 0.01`, the tool
/// 1 m out. The joint's inertia is `2 * 0.5^2 + 0.01 = 0.51` kg m^2; a point `r` from the
/// axis moving along `n` at `w x r . n` per unit joint speed has the apparent mass
/// `0.51 / (w x r . n)^2`: 0.51 kg along z at the tool, 12.75 kg along x at a point 0.2 m
/// above it (lever 0.2 m), and none along y (infinite); a torque accelerates those points
/// by the lever over the joint's inertia.
#[test]
fn apparent_mass_and_acceleration_match_the_joint_inertia_and_its_lever() {
    let urdf = r#"<robot name="one">
        <link name="base"/>
        <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
            <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
            <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <joint name="t" type="fixed"><parent link="l1"/><child link="tool"/><origin xyz="1 0 0"/></joint>
        <link name="tool"/></robot>"#;
    let arm = Arm::from_urdf_str(urdf, Some("tool"), "one.urdf").unwrap();
    let tool = nalgebra::Point3::new(1.0, 0.0, 0.0);
    let above = nalgebra::Point3::new(1.0, 0.0, 0.2);
    let along_z = arm.apparent_mass(&[0.0], &tool, &Vector3::z());
    let along_x = arm.apparent_mass(&[0.0], &above, &Vector3::x());
    assert!((along_z - 0.51).abs() < 1e-12, "{along_z}");
    assert!((along_x - 12.75).abs() < 1e-10, "{along_x}");
    assert!(arm
        .apparent_mass(&[0.0], &tool, &Vector3::y())
        .is_infinite());
    // 1 N m about y turns the joint at 1/0.51 rad/s^2: the tool, 1 m out along x, goes
    // down (w x r = -z) at that rate, and the point 0.2 m above it along x at 0.2 of it
    let tau = DVector::from_element(1, 1.0);
    let down = arm.acceleration_along(&[0.0], &tool, &Vector3::z(), &tau);
    let forward = arm.acceleration_along(&[0.0], &above, &Vector3::x(), &tau);
    assert!((down + 1.0 / 0.51).abs() < 1e-12, "{down}");
    assert!((forward - 0.2 / 0.51).abs() < 1e-12, "{forward}");
}
