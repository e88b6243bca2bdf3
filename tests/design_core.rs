//! The design core against independent computations: the paper's printed numbers
//! (eq 32-35, corrected as in notes-on-the-paper.md section 6), identities of the modified
//! problem, and norms recomputed by a dense sweep of polynomials evaluated from scratch.

use num_complex::Complex64;
use testbench::lti::{Poly, Tf};
use testbench::robust::{
    synthesize, Design, Environment, Problem, Route, SynthesisError, TargetDynamics,
};

fn paper_problem() -> Problem {
    Problem {
        w1: Tf::from_real(0.5, &[-1.0], &[-0.01]),
        w2: Tf::from_real(1.2, &[-1.0 / 1.2], &[-10.0]),
        env: Environment::stiffness(1e5),
        g: TargetDynamics {
            kp: 1600.0,
            kv: 80.0,
        },
        tau: 0.001,
    }
}

fn real_sorted(v: &[Complex64]) -> Vec<f64> {
    assert!(v.iter().all(|z| z.im == 0.0), "expected real roots: {v:?}");
    let mut r: Vec<f64> = v.iter().map(|z| z.re).collect();
    r.sort_by(f64::total_cmp);
    r
}

/// Within `rel` of the printed value, or within half a unit of its last printed digit.
fn assert_printed(got: f64, printed: &str, rel: f64, what: &str) {
    let want: f64 = printed.parse().unwrap();
    let decimals = printed.split('.').nth(1).map_or(0, str::len) as i32;
    let half_unit = 0.5 * 10f64.powi(-decimals) / want.abs();
    assert_rel(got, want, rel.max(half_unit), what);
}

fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    let rel = ((got - want) / want).abs();
    println!("{what}: {got} vs printed {want} (relative {rel:.1e})");
    assert!(
        rel <= tol,
        "{what}: {got} vs {want}, relative {rel:.2e} > {tol:.0e}"
    );
}

#[test]
fn paper_route_reproduces_eq_32_and_corrected_eq_35() {
    let d = synthesize(&paper_problem(), Route::Paper { cancel_tol: 0.02 }).unwrap();
    // eq 32: Q = 2.78e-6 (s+40)^2 (s+10)(s+1.38) / ((s+3.81)(s+1.01)), printed to 3 digits
    assert_rel(d.q.gain, 2.78e-6, 5e-3, "Q gain");
    assert_eq!(real_sorted(&d.q.zeros)[..2], [-40.0, -40.0]);
    let qz = real_sorted(&d.q.zeros);
    assert_rel(qz[2], -10.0, 1e-9, "Q zero");
    assert_rel(qz[3], -1.38, 5e-3, "Q zero");
    let qp = real_sorted(&d.q.poles);
    assert_rel(qp[0], -3.81, 5e-3, "Q pole");
    assert_rel(qp[1], -1.01, 5e-3, "Q pole");
    assert_eq!(d.k, 2, "the roll-off order of eq 34");
    // eq 35 (with 425.3 read as 475.3 and +0.0113 as -0.0113): reproducible to ~2e-4
    let h = &d.h;
    assert_printed(h.gain, "2.7914", 2e-4, "H gain");
    let hz = real_sorted(&h.zeros);
    assert_eq!(hz[..2], [-40.0, -40.0]);
    assert_rel(hz[2], -10.0, 1e-9, "H zero");
    assert_printed(hz[3], "-1.3849", 2e-4, "H zero");
    let hp = real_sorted(&h.poles);
    assert_printed(hp[0], "-1527", 2e-4, "H pole");
    assert_printed(hp[1], "-475.3", 2e-4, "H pole");
    assert_printed(hp[2], "-2.284", 2e-4, "H pole");
    // the pole near the origin is hypersensitive: right half-plane, within 10%
    assert_rel(hp[3], 0.0113, 0.1, "H unstable pole");
    // closed loop (s+1000)^2 (s+3.81)(s+1.01) times the (s+40)^2 that H's zeros cancel
    let cl = real_sorted(&d.analysis.closed_loop_poles);
    let want = [-1000.0, -1000.0, -40.0, -40.0, -3.8096, -1.0096];
    for (g, w) in cl.iter().zip(want) {
        assert_rel(*g, w, 1e-4, "closed-loop pole");
    }
    assert!(d.analysis.stable);
    assert!(d
        .analysis
        .warnings
        .iter()
        .any(|w| w.contains("free motion (E = 0) is unstable")));
}

#[test]
fn exact_route_is_better_and_has_three_poles() {
    let exact = synthesize(&paper_problem(), Route::Exact).unwrap();
    let paper = synthesize(&paper_problem(), Route::Paper { cancel_tol: 0.02 }).unwrap();
    assert_eq!(exact.interpolation_points.len(), 2);
    assert_eq!(paper.interpolation_points.len(), 1);
    assert_eq!(exact.q.poles.len(), 3);
    println!(
        "lambda exact {} paper {}",
        exact.lambda_opt, paper.lambda_opt
    );
    assert!(exact.lambda_opt < paper.lambda_opt);
    assert_eq!(paper.lambda_paper, Some(paper.lambda_opt));
    assert_eq!(paper.lambda_exact, exact.lambda_opt);
    assert!(exact.analysis.stable);
}

/// `|T_1 - T_2 Q| = lambda` on the whole axis for the formal optimum (the error is
/// lambda times an all-pass), so `|W_1 S|^2 + |W_2 T|^2 = U_3 + (1/2 - U_3) lambda^2`:
/// checked with S and T computed from Q and P directly.
fn check_formal_identity(problem: &Problem, d: &Design) {
    let p = testbench::robust::plant(&problem.env, &problem.g);
    let w1_sq = |w: f64| problem.w1.mag(w).powi(2);
    let w2_sq = |w: f64| problem.w2.mag(w).powi(2);
    for w in [0.0, 0.02, 0.7, 1.0, 3.0, 9.0, 55.0, 400.0, 2e4] {
        let pq = p.freq(w) * d.q.freq(w);
        let s = 1.0 - pq;
        let a = w1_sq(w) * s.norm_sqr();
        let b = w2_sq(w) * pq.norm_sqr();
        let u3 = w1_sq(w) * w2_sq(w) / (w1_sq(w) + w2_sq(w));
        let want = u3 + (0.5 - u3) * d.lambda_opt * d.lambda_opt;
        assert!(
            ((a + b) - want).abs() <= 1e-7 * want,
            "omega {w}: {} vs {want}",
            a + b
        );
    }
}

#[test]
fn formal_optimum_flattens_the_modified_criterion() {
    let problem = paper_problem();
    check_formal_identity(&problem, &synthesize(&problem, Route::Exact).unwrap());
}

/// Independent sweep: S_ff from the expanded polynomials G den_H and E num_H at
/// 20 000 log-spaced points, against the reported suprema.
fn check_norms_by_sweep(problem: &Problem, d: &Design) {
    let g = problem.g.poly();
    let e = problem.env.poly();
    let nh = d.h.num_poly();
    let dh = d.h.den_poly();
    let (mut a_max, mut b_max, mut psi_max, mut gam_max) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let n = 20_000;
    for i in 0..=n {
        let w = 10f64.powf(-4.0 + 9.0 * i as f64 / n as f64);
        let s = Complex64::new(0.0, w);
        let gd = g.eval(s) * dh.eval(s);
        let en = e.eval(s) * nh.eval(s);
        let sff = gd / (gd + en);
        let tff = en / (gd + en);
        assert!((sff + tff - 1.0).norm() < 1e-12, "S + T = 1");
        let a = problem.w1.mag(w) * sff.norm();
        let b = problem.w2.mag(w) * tff.norm();
        a_max = a_max.max(a);
        b_max = b_max.max(b);
        psi_max = psi_max.max(a + b);
        gam_max = gam_max.max(a * a + b * b);
    }
    let c = &d.analysis.conditions;
    for (name, sweep, reported) in [
        ("||W1 Sff||", a_max, c.w1_s_ff.value),
        ("||W2 Tff||", b_max, c.w2_t_ff.value),
        ("Psi", psi_max, c.psi.value),
        ("Gamma", gam_max, c.gamma.value),
    ] {
        println!("{name}: reported {reported}, sweep {sweep}");
        assert!(
            sweep <= reported * (1.0 + 1e-9),
            "{name}: sweep above the supremum"
        );
        assert!(
            sweep >= reported * (1.0 - 1e-5),
            "{name}: {sweep} vs {reported}"
        );
    }
    assert!(
        c.gamma.value < 0.5 && c.psi.value < 1.0,
        "the design meets eq 17 and 19"
    );
    assert!(c.psi.value <= (2.0 * c.gamma.value).sqrt() + 1e-12, "eq 18");
}

#[test]
fn reported_norms_match_an_independent_sweep_of_the_returned_h() {
    let problem = paper_problem();
    for route in [Route::Exact, Route::Paper { cancel_tol: 0.02 }] {
        check_norms_by_sweep(&problem, &synthesize(&problem, route).unwrap());
    }
}

#[test]
fn roll_off_changes_the_norms() {
    // notes section 6: Gamma and ||W1 Sff|| rise from the formal to the rolled-off design
    let problem = paper_problem();
    let d = synthesize(&problem, Route::Exact).unwrap();
    let formal_gamma =
        0.5 * d.lambda_opt.powi(2) + (1.0 - d.lambda_opt.powi(2)) * 0.5f64.min(u3_sup(&problem));
    println!(
        "formal Gamma bound {formal_gamma}, rolled-off {}",
        d.analysis.conditions.gamma.value
    );
    assert!(d.analysis.conditions.gamma.value > formal_gamma);
}

fn u3_sup(p: &Problem) -> f64 {
    (0..=4000)
        .map(|i| {
            let w = 10f64.powf(-4.0 + 9.0 * i as f64 / 4000.0);
            let (a, b) = (p.w1.mag(w).powi(2), p.w2.mag(w).powi(2));
            a * b / (a + b)
        })
        .fold(0.0, f64::max)
}

#[test]
fn general_plant_with_mass_damping_and_second_order_weights() {
    let problem = Problem {
        w1: Tf::from_real(0.4, &[-2.0, -3.0], &[-0.05, -0.2]),
        w2: Tf::new(
            1.5,
            vec![Complex64::new(-30.0, 0.0), Complex64::new(-8.0, 0.0)],
            vec![Complex64::new(-60.0, 40.0), Complex64::new(-60.0, -40.0)],
        ),
        env: Environment {
            mass: 0.5,
            damping: 50.0,
            stiffness: 2e4,
        },
        g: TargetDynamics {
            kp: 900.0,
            kv: 70.0,
        },
        tau: 0.0005,
    };
    let d = synthesize(&problem, Route::Exact).unwrap();
    println!(
        "lambda {} points {:?}\nQ = {}\nH = {}",
        d.lambda_opt, d.interpolation_points, d.q, d.h
    );
    assert!(d.interpolation_points.len() >= 2);
    assert!(d.analysis.stable);
    assert!(d.h.is_proper());
    check_formal_identity(&problem, &d);
    check_norms_by_sweep(&problem, &d);
}

#[test]
fn one_point_problem_matches_the_closed_form() {
    // With W1 = k1 (s + a)/(s + b) and W2 a constant, U1 has one RHP pole; the optimum is
    // X = T1(p) and lambda = |T1(p)|. Check the value through the identity at one
    // frequency: Gamma(omega) of the formal Q equals U3 + (1/2 - U3) lambda^2.
    let problem = Problem {
        w1: Tf::from_real(0.3, &[-1.0], &[-0.02]),
        w2: Tf::constant(0.4),
        env: Environment::stiffness(5e4),
        g: TargetDynamics {
            kp: 400.0,
            kv: 40.0,
        },
        tau: 0.001,
    };
    let d = synthesize(&problem, Route::Exact).unwrap();
    assert_eq!(d.interpolation_points.len(), 1);
    check_formal_identity(&problem, &d);
}

#[test]
fn unsolvable_problems_say_why() {
    let mut p = paper_problem();
    p.w2 = Tf::constant(1.5);
    p.w1 = Tf::constant(1.5);
    match synthesize(&p, Route::Exact) {
        Err(SynthesisError::U3TooLarge { .. }) => {}
        other => panic!("expected U3TooLarge, got {other:?}"),
    }
    let mut p = paper_problem();
    p.w1 = Tf::from_real(50.0, &[-1.0], &[-0.01]);
    p.w2 = Tf::from_real(0.05, &[-200.0], &[-10.0]);
    let e = synthesize(&p, Route::Exact).unwrap_err();
    assert!(e.to_string().starts_with("not solvable"), "{e}");
    let mut p = paper_problem();
    p.w1 = Tf::from_real(0.5, &[-1.0], &[0.01]);
    assert!(matches!(
        synthesize(&p, Route::Exact),
        Err(SynthesisError::BadWeight { name: "W1", .. })
    ));
}

#[test]
fn characteristic_polynomial_roots_are_the_loop_poles() {
    let d = synthesize(&paper_problem(), Route::Exact).unwrap();
    let chi = testbench::robust::analysis::characteristic_polynomial(
        &Poly::constant(1e5),
        &TargetDynamics {
            kp: 1600.0,
            kv: 80.0,
        }
        .poly(),
        &d.h,
    );
    for p in &d.analysis.closed_loop_poles {
        // 1 + P H = 0 at each closed-loop pole that H and G do not cancel
        let scale: f64 = chi
            .coeffs()
            .iter()
            .enumerate()
            .map(|(i, c)| c.abs() * p.norm().powi(i as i32))
            .sum();
        assert!(chi.eval(*p).norm() <= 1e-10 * scale);
    }
}
