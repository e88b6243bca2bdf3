//! The uncertainty weight that covers a scenario's box (`w2: Cover(...)`,
//! `testbench cover`): against a brute-force maximum, in the design it feeds, and as the
//! command reports it.

mod common;
use common::{scratch, testbench};
use num_complex::Complex64;
use std::path::Path;
use testbench::robust::Environment;
use testbench::run::Plan;

const SCENARIO: &str = "scenarios/robust_guarantee.ron";

/// At every frequency of the fit's grid, the largest relative error over a dense grid of
/// the box (11 values a parameter) and of the delay (256 values; where the delay's phase
/// spans a full turn, every phase is reached and the worst is `|E_k/E| + 1`) stays at or
/// under the corners' closed form and within 1% of it, and `|W2|` stays above the margin
/// times it.
#[test]
fn the_cover_matches_a_brute_force_maximum_over_the_box() {
    let loaded = testbench::scenario::load(Path::new(SCENARIO)).unwrap();
    let u = testbench::run::uncertainty(&loaded);
    assert_eq!(u.delay, 0.5e-3, "half of the 1 ms control period");
    let p = Plan::new(loaded).unwrap();
    let cover = p.cover().expect("the scenario asks for a cover");
    assert_eq!(
        &p.weights().unwrap().1,
        &cover.w2,
        "the design uses the cover"
    );
    let axis = |(lo, hi): (f64, f64), n: usize| {
        (0..n).map(move |i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
    };
    let mut boxes = Vec::new();
    for stiffness in axis(u.bx.stiffness, 11) {
        for damping in axis(u.bx.damping, 11) {
            for mass in axis(u.bx.mass, 11) {
                boxes.push(Environment {
                    mass,
                    damping,
                    stiffness,
                });
            }
        }
    }
    let delays: Vec<f64> = axis((0.0, u.delay), 256).collect();
    for w in u.grid() {
        let s = Complex64::new(0.0, w);
        let e0 = u.nominal.poly().eval(s);
        let brute = boxes
            .iter()
            .flat_map(|e| {
                let a = e.poly().eval(s) / e0;
                let full_turn = w * u.delay >= std::f64::consts::TAU;
                delays.iter().map(move |d| match full_turn {
                    true => a.norm() + 1.0,
                    false => (a * Complex64::from_polar(1.0, -w * d) - 1.0).norm(),
                })
            })
            .fold(0.0, f64::max);
        let bound = u.bound(w).value;
        assert!(
            brute <= bound * (1.0 + 1e-12),
            "{w} rad/s: {brute} > {bound}"
        );
        assert!(brute >= 0.99 * bound, "{w} rad/s: {brute} < 0.99 x {bound}");
        let m = cover.w2.mag(w);
        assert!(
            m >= 1.05 * brute * (1.0 - 1e-9),
            "{w} rad/s: |W2| = {m}, {brute}"
        );
    }
}

#[test]
fn cover_prints_the_weight_and_the_design_that_holds_for_the_box() {
    let (code, out, err) = testbench(&["cover", SCENARIO]);
    assert_eq!(code, 0, "{err}");
    for line in [
        "box       K_E in [90000, 110000] N/m, C_E in [18, 22] N s/m, M_E in [0.045, 0.055] kg",
        "delay     up to 0.5 ms",
        "W2        order 2, margin 1.05: W2 = ",
        "robust performance holds for every environment of the box",
    ] {
        assert!(out.contains(line), "{line}\n{out}");
    }
    // a first-order weight, asked for on the command line, is looser on average
    let excess = |out: &str| -> f64 {
        let at = out.find("on average ").unwrap() + "on average ".len();
        out[at..].split(' ').next().unwrap().parse().unwrap()
    };
    let (code, first, err) = testbench(&["cover", SCENARIO, "--order", "1"]);
    assert_eq!(code, 0, "{err}");
    assert!(first.contains("order 1, margin 1.05"), "{first}");
    assert!(excess(&first) > excess(&out), "{first}\n{out}");
}

/// `robust_guarantee` with another stiffness range, written to a scratch file.
fn with_stiffness(name: &str, stiffness: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(SCENARIO).unwrap();
    let from = "stiffness: Uniform(9e4, 1.1e5),";
    assert!(text.contains(from));
    let dir = scratch(name);
    let path = dir.join("scenario.ron");
    let text = text
        .replacen(from, &format!("stiffness: {stiffness},"), 1)
        .replace(
            "../assets/",
            &format!("{}/assets/", env!("CARGO_MANIFEST_DIR")),
        );
    std::fs::write(&path, text).unwrap();
    path
}

/// A box too wide for W1: at low frequency the stiffest corner is 9 times the nominal's
/// error away while W1 asks for |S| < 1/50, so no H meets robust performance. `cover` says
/// where and why (exit 1); `run` refuses to synthesise (exit 2).
#[test]
fn a_box_too_wide_for_w1_is_explained() {
    let path = with_stiffness("cover_wide", "Uniform(2e4, 1e6)");
    let file = path.to_str().unwrap();
    let (code, out, err) = testbench(&["cover", file]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("impossible at "), "{out}");
    assert!(out.contains("corner K_E = 1.00000e6 N/m"), "{out}");
    assert!(out.contains("|E_k/E - 1| = 9"), "{out}");
    let (code, _, err) = testbench(&["check", file]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("controller.compensator"), "{err}");
}
