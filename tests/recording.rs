//! The `.rrd` recording of a run, decoded with the rerun crate's own reader: entity
//! paths, samples per series after decimation, values equal to the trace CSV, the choice
//! of cases, and a run that asked to stream to a viewer that is not there.

use std::path::Path;

mod common;
use common::rrd::decode;
use common::{scratch, testbench};

const QUICK: &str = "tests/scenarios/quick.ron";

#[test]
fn recording_holds_the_chosen_cases_decimated_and_equal_to_the_trace() {
    let d = scratch("rec-cases");
    let (code, out, err) = testbench(&[
        "run",
        QUICK,
        "--quiet",
        "--traces",
        "--record",
        "Cases([1, 3])",
        "--decimate",
        "7",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let rec = decode(&d.join("quick/recording.rrd"));
    assert!(rec.blueprint, "a default view comes with the recording");
    // the 3D view of each of the two cases starts with the eye that frames the scene
    let eyes = (rec.blueprint_entities.iter())
        .filter(|e| e.starts_with("/view/") && e.ends_with("/EyeControls3D"))
        .count();
    assert_eq!(eyes, 2, "{:?}", rec.blueprint_entities);
    assert!(!d.join("quick/recording.rrd.partial").exists());
    for e in [
        "/cases/0003/force/f_s",
        "/cases/0003/force/f_d",
        "/cases/0003/force/error",
        "/cases/0003/position/x",
        "/cases/0003/position/x_d",
        "/cases/0003/position/x_0",
        "/cases/0003/joints/j1",
        "/cases/0003/world/arm/link1",
        "/cases/0003/world/arm/link3",
        "/cases/0003/world/body",
        "/cases/0003/world/contact_force",
        "/cases/0003/info",
        "/cases/0001/force/f_s",
        "/design/sensitivity/S_ff",
        "/design/complementary_sensitivity/inv_W2",
        "/summary/force_rms/pass",
        "/summary/margin/pass",
        "/plots/force_rms_vs_stiffness",
        "/plots/force_rms_vs_damping",
        "/plots/force_rms_vs_surface_offset",
        "/plots/stiffness_damping",
    ] {
        assert!(
            rec.entities.iter().any(|x| x == e),
            "{e} missing from {:?}",
            rec.entities
        );
    }
    assert!(
        !rec.entities
            .iter()
            .any(|e| e.starts_with("/cases/0000") || e.starts_with("/cases/nominal")),
        "only the chosen cases"
    );
    let csv = std::fs::read_to_string(d.join("quick/traces/case_0003.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let f_s = &rec.scalars["/cases/0003/force/f_s"];
    assert_eq!(
        f_s.len(),
        rows.len().div_ceil(7),
        "every 7th of {} steps",
        rows.len()
    );
    for (k, (t, f)) in f_s.iter().enumerate() {
        let row = &rows[7 * k];
        assert_eq!(*f, row[3], "f_s at row {}", 7 * k);
        assert!(
            (*t as f64 * 1e-9 - row[0]).abs() < 1e-9,
            "sim_time at row {}",
            7 * k
        );
    }
    let error = &rec.scalars["/cases/0003/force/error"];
    for (k, (_, e)) in error.iter().enumerate() {
        assert_eq!(
            *e,
            rows[7 * k][5] - rows[7 * k][3],
            "f_d - f_s at row {}",
            7 * k
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn worst_cases_and_the_nominal_case_by_default() {
    let d = scratch("rec-worst");
    let (code, out, err) = testbench(&[
        "run",
        QUICK,
        "--quiet",
        "--traces",
        "--record",
        "Worst(2)",
        "--decimate",
        "7",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let rec = decode(&d.join("quick/recording.rrd"));
    let mut recorded: Vec<String> = rec
        .entities
        .iter()
        .filter_map(|e| {
            e.strip_prefix("/cases/")?
                .split('/')
                .next()
                .map(String::from)
        })
        .collect();
    recorded.sort();
    recorded.dedup();
    // the two largest force_rms of cases.csv
    let csv = std::fs::read_to_string(d.join("quick/cases.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "force_rms").unwrap();
    let mut rms: Vec<(f64, usize)> = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[col].parse().unwrap(), v[0].parse().unwrap())
        })
        .collect();
    rms.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut expected: Vec<String> = rms[..2].iter().map(|(_, i)| format!("{i:04}")).collect();
    expected.push("nominal".into());
    expected.sort();
    assert_eq!(recorded, expected);
    // the worst case, kept from the run itself, logs what the run measured, bit for bit
    let worst = format!("/cases/{:04}/force/f_s", rms[0].1);
    let f_s = &rec.scalars[&worst];
    let csv = std::fs::read_to_string(d.join(format!("quick/traces/case_{:04}.csv", rms[0].1)));
    let rows: Vec<Vec<f64>> = csv
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(f_s.len(), rows.len().div_ceil(7));
    for (k, (_, f)) in f_s.iter().enumerate() {
        assert_eq!(*f, rows[7 * k][3], "f_s at row {}", 7 * k);
    }
    // the 3D scene every 42nd step (the multiple of 7 nearest 10 ms at 0.25 ms), for the
    // kept worst case (its trace decimated by 7) as for the nominal case (whole)
    for label in [format!("{:04}", rms[0].1), "nominal".into()] {
        let frames = rec.sim_rows[&format!("/cases/{label}/world/body")];
        assert_eq!(frames, rows.len().div_ceil(42), "case {label}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// `Worst(n)` keeps the worst cases' traces from the run, and the recorder simulates
/// nothing: the nominal case (not one of the run's) is the run's to simulate, for an
/// observer that wants it.
#[test]
fn worst_cases_are_not_simulated_twice() {
    use testbench::recording::{CaseLabel, RecordTarget, Recorder};
    use testbench::run::{case_indices, run_cases, CaseObserver, Plan, RunOptions};
    use testbench::scenario::RecordCases;
    let d = scratch("rec-once");
    let p = Plan::new(testbench::scenario::load(Path::new(QUICK)).unwrap()).unwrap();
    let target = RecordTarget {
        file: d.join("recording.rrd"),
        connect: None,
    };
    let indices = case_indices(&p, None, None);
    let recorder = Recorder::open(&p, (&RecordCases::Worst(2), &indices), None, &target)
        .unwrap()
        .unwrap();
    let stream = recorder.observer(&p);
    let observers: Vec<&dyn CaseObserver> = vec![&stream];
    let results = run_cases(&p, &indices, &RunOptions::default(), &observers);
    assert!(stream.wants_nominal());
    let finished = recorder
        .finish(&p, &results.unwrap().iter().collect(), &[])
        .unwrap();
    let rec = decode(finished.file.as_ref().unwrap());
    let traced: Vec<&String> = rec
        .entities
        .iter()
        .filter(|e| e.ends_with("/force/f_s"))
        .collect();
    assert_eq!(traced.len(), 2, "the two worst cases alone: {traced:?}");
    assert!(!traced
        .iter()
        .any(|e| e.contains(&CaseLabel::Nominal.to_string())));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn no_recording_and_no_viewer() {
    let d = scratch("rec-none");
    let (code, _, err) = testbench(&[
        "run",
        QUICK,
        "--quiet",
        "--record",
        "None",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!d.join("quick/recording.rrd").exists());
    assert!(d.join("quick/cases.csv").exists());
    // nothing listens on this port: the run completes, records the file, says so once
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let (code, _, err) = testbench(&[
        "run",
        QUICK,
        "--quiet",
        "--record",
        "Cases([0])",
        "--connect",
        &url,
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        err.matches("streaming to the viewer not possible").count(),
        1,
        "{err}"
    );
    assert!(decode(&d.join("quick/recording.rrd"))
        .entities
        .iter()
        .any(|e| e == "/cases/0000/force/f_s"));
    for (bad, why) in [
        ("Worst(x)", "Worst(N)"),
        ("Cases([99])", "case 99 does not exist"),
    ] {
        let (code, _, err) = testbench(&[
            "run",
            QUICK,
            "--quiet",
            "--record",
            bad,
            "--out",
            d.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains(why), "{bad}: {err}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn design_leaves_a_recording_of_its_frequency_responses() {
    let d = scratch("rec-design");
    let file = d.join("design.rrd");
    let (code, _, err) = testbench(&["design", "--paper-route", "--rrd", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let rec = decode(&file);
    assert!(rec.blueprint);
    let s_ff = &rec.scalars["/design/sensitivity/S_ff"];
    let inv_w1 = &rec.scalars["/design/sensitivity/inv_W1"];
    assert_eq!(s_ff.len(), inv_w1.len());
    // |S_ff| in dB at the lowest frequency: the loop's static error is tiny, and the
    // design meets eq 14 (|W1 S_ff| < 1, i.e. |S_ff| below 1/|W1|) at every frequency
    assert!(s_ff[0].1 < -40.0, "{:?}", s_ff[0]);
    for (s, w) in s_ff.iter().zip(inv_w1) {
        assert_eq!(s.0, w.0, "same log10(omega) grid");
        assert!(s.1 < w.1, "|S_ff| {} dB above 1/|W1| {} dB", s.1, w.1);
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// The contact force is the whole force: its part along the surface normal is the normal
/// force `f_s`, and on a tilted surface with friction it has a tangential part, inside the
/// friction cone and in the direction friction must act (the contact pair's total impulse
/// is normal only; the plant adds the contacts' friction impulses).
#[test]
fn the_contact_force_has_its_tangential_part() {
    use testbench::run::{run_case, Case, Plan, Watch};
    let text = std::fs::read_to_string(QUICK).unwrap();
    let from = "surface: (normal: [0.0, 0.0, 1.0], gap: 0.01, offset: Uniform(-0.002, 0.002)),";
    assert!(text.contains(from));
    let text = text.replacen(
        from,
        "friction: Fixed(0.3),\n        surface: (normal: [0.0, 0.0, 1.0], gap: 0.01, tilt: Fixed(0.1), tilt_axis: [0.0, 1.0, 0.0]),",
        1,
    );
    let p = Plan::new(testbench::scenario::from_text(text, Path::new(QUICK)).unwrap()).unwrap();
    let (result, trace) = run_case(&p, 0, p.case_params(0), true, &Watch::default(), None).unwrap();
    assert!(result.passed(), "{}", result.reasons());
    let rows = trace.unwrap().rows;
    // the tilted surface's inward normal (0.1 rad about y, in the arm's plane)
    let body = Case::with_params(&p, 0, p.case_params(0)).contact_body();
    let inward = -nalgebra::Vector3::from(body.normal).normalize();
    let mut largest: f64 = 0.0;
    for r in rows
        .iter()
        .filter(|r| r.contact_point.is_some() && r.f_s > 0.1)
    {
        let f = nalgebra::Vector3::from(r.contact_force);
        let normal = f.dot(&inward);
        let t = f - inward * normal;
        // friction is tangent to the contact manifold's normal, which leans from the
        // face's by rounding only
        let off = (normal - r.f_s).abs();
        assert!(
            off <= 1e-4 * t.norm() + 1e-9 * r.f_s,
            "{normal} vs {} at {}",
            r.f_s,
            r.t
        );
        // (the one solver iteration clamps against its own pass's normal impulse: 1e-4)
        assert!(
            t.norm() <= 0.3 * normal * (1.0 + 1e-4),
            "outside the friction cone at {}: {} of {normal}",
            r.t,
            t.norm()
        );
        largest = largest.max(t.norm() / normal);
    }
    // at impact the tool slides and friction reaches the cone's edge
    assert!(largest > 0.25, "largest tangential/normal {largest}");
    // at rest the pressed tool would slide the way the outward normal leans (+x here)
    // without friction; friction holds it, and so drags the body that way
    let last = rows
        .iter()
        .rev()
        .find(|r| r.contact_point.is_some())
        .unwrap();
    let f = nalgebra::Vector3::from(last.contact_force);
    let t = f - inward * f.dot(&inward);
    assert!(t.x > 0.0, "tangential part at rest {:?}", t.as_slice());
}

/// A URDF with visual elements is drawn with them (a mesh in its material's colour, the
/// primitives as they are), not with its collision shapes.
#[test]
fn the_arm_is_drawn_with_its_visual_meshes() {
    let d = scratch("rec-visuals");
    std::fs::create_dir_all(&d).unwrap();
    // a tetrahedron as the first link's visual mesh, an orange material
    std::fs::write(
        d.join("link1.obj"),
        "v 0 0 0\nv 0.4 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let urdf = std::fs::read_to_string("assets/planar3.urdf").unwrap().replacen(
        "  <link name=\"link1\">",
        "  <link name=\"link1\">\n    <visual><geometry><mesh filename=\"link1.obj\"/></geometry>\n      <material name=\"orange\"><color rgba=\"1 0.5 0 1\"/></material></visual>\n    <visual><origin xyz=\"0.4 0 0\"/><geometry><sphere radius=\"0.03\"/></geometry></visual>",
        1,
    );
    std::fs::write(d.join("arm.urdf"), urdf).unwrap();
    let scenario = std::fs::read_to_string(QUICK).unwrap().replace(
        "../../assets/planar3.urdf",
        d.join("arm.urdf").to_str().unwrap(),
    );
    let file = d.join("visual.ron");
    std::fs::write(&file, scenario).unwrap();
    let out = d.join("out");
    let (code, stdout, err) = testbench(&[
        "run",
        file.to_str().unwrap(),
        "--quiet",
        "--record",
        "Cases([0, 1])",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(code <= 1, "{stdout}{err}");
    let rec = decode(&out.join("quick/recording.rrd"));
    // the mesh, read once, is drawn for each case
    for e in [
        "/cases/0000/world/arm/link1/visual_0",
        "/cases/0000/world/arm/link1/visual_1",
        "/cases/0001/world/arm/link1/visual_0",
        "/cases/0001/world/arm/link1/visual_1",
    ] {
        assert!(
            rec.entities.iter().any(|x| x == e),
            "{e} in {:?}",
            rec.entities
        );
    }
    for case in ["0000", "0001"] {
        let mesh = &rec.components[&format!("/cases/{case}/world/arm/link1/visual_0")];
        assert!(
            mesh.iter().any(|c| c == "Mesh3D:vertex_positions"),
            "case {case}: {mesh:?}"
        );
    }
    assert!(
        !rec.entities.iter().any(|x| x.contains("/shape_")),
        "collision shapes drawn as well: {:?}",
        rec.entities
    );
}

#[test]
fn a_tapped_case_hands_over_its_trace_in_pieces_and_keeps_none() {
    use std::sync::Mutex;
    use testbench::run::{run_case, Plan, Tap, TracePiece, Watch};
    let p = Plan::new(testbench::scenario::load(Path::new(QUICK)).unwrap()).unwrap();
    let (_, whole) = run_case(&p, 3, p.case_params(3), true, &Watch::default(), None).unwrap();
    let whole = whole.unwrap();
    let pieces = Mutex::new(Vec::new());
    let sink = |piece: TracePiece<'_>| {
        let mut got = pieces.lock().unwrap();
        got.push((piece.first_row, piece.rows.to_vec(), piece.joints.to_vec()));
    };
    let tap = Tap {
        piece: 700,
        interval: std::time::Duration::ZERO,
        sink: &sink,
    };
    let (_, kept) = run_case(&p, 3, p.case_params(3), false, &Watch::default(), Some(tap)).unwrap();
    assert!(kept.is_none(), "the trace was not asked to be kept");
    let pieces = pieces.into_inner().unwrap();
    let steps = whole.rows.len();
    assert_eq!(pieces.len(), steps.div_ceil(700));
    let mut next = 0;
    for (first, rows, joints) in &pieces {
        assert_eq!(*first, next, "pieces follow one another");
        assert!(rows.len() <= 700);
        assert_eq!(rows[..], whole.rows[next..next + rows.len()]);
        assert_eq!(joints.len(), rows.len() * 3);
        assert_eq!(joints[..], whole.joints[next * 3..(next + rows.len()) * 3]);
        next += rows.len();
    }
    assert_eq!(next, steps);
}

/// A 7-DoF arm's recording plots all seven joints, each in its own colour, in a joints
/// view tall enough for a seven-line legend (the blueprint's row share, in its unit test).
#[test]
fn a_seven_joint_arm_records_every_joint() {
    let d = scratch("rec-seven");
    let (code, out, err) = testbench(&[
        "run",
        "scenarios/panda_press.ron",
        "--quiet",
        "--case",
        "0",
        "--no-verify-step",
        "--record",
        "Cases([0])",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let rec = decode(&d.join("panda_press/case_0000/recording.rrd"));
    let joints: Vec<&String> = (rec.entities.iter())
        .filter(|e| e.starts_with("/cases/0000/joints/"))
        .collect();
    assert_eq!(joints.len(), 7, "{joints:?}");
    for j in 1..=7 {
        let e = format!("/cases/0000/joints/panda_joint{j}");
        assert!(rec.scalars.get(&e).is_some_and(|s| !s.is_empty()), "{e}");
        let style = &rec.components[&e];
        assert!(style.iter().any(|c| c.contains("color")), "{e}: {style:?}");
    }
}
