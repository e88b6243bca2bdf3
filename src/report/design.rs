//! Reports of `testbench design` and `testbench analyze`: the text a designer reads and
//! the JSON a script reads (documented in `docs/design-json.md`).

use crate::lti::tf::{complex6, sig6};
use crate::lti::Tf;
use crate::robust::{Analysis, Design, Environment, Route, TargetDynamics};
use serde_json::{json, Value};
use std::fmt::Write;

/// The inputs of a design or an analysis, echoed in reports.
#[derive(Clone, Debug)]
pub struct Inputs {
    /// `W_1`.
    pub w1: Tf,
    /// `W_2`.
    pub w2: Tf,
    /// The nominal environment.
    pub env: Environment,
    /// The target dynamics.
    pub g: TargetDynamics,
}

fn peak_json(p: &crate::lti::Peak) -> Value {
    json!({ "value": p.value, "omega": if p.omega.is_finite() { json!(p.omega) } else { Value::Null } })
}

fn analysis_json(a: &Analysis) -> serde_json::Map<String, Value> {
    let c = &a.conditions;
    let mut m = serde_json::Map::new();
    m.insert("h".into(), json!(a.h));
    m.insert(
        "norms".into(),
        json!({
            "w1_s_ff": peak_json(&c.w1_s_ff),
            "w2_t_ff": peak_json(&c.w2_t_ff),
            "psi": peak_json(&c.psi),
            "gamma": peak_json(&c.gamma),
            "w1_s_xx": peak_json(&c.w1_s_xx),
            "rp_position": peak_json(&c.rp_position),
            "min_weight": peak_json(&c.min_weight),
        }),
    );
    m.insert(
        "conditions".into(),
        Value::Array(
            c.rows()
                .iter()
                .map(|r| {
                    json!({"key": r.key, "name": r.name, "value": r.peak.value,
                           "omega": peak_json(&r.peak)["omega"], "bound": r.bound, "pass": r.pass})
                })
                .collect(),
        ),
    );
    m.insert("s_ff_dc".into(), json!(a.s_ff_dc));
    m.insert(
        "closed_loop_poles".into(),
        json!(a
            .closed_loop_poles
            .iter()
            .map(|z| [z.re, z.im])
            .collect::<Vec<_>>()),
    );
    m.insert("stable".into(), json!(a.stable));
    m.insert("warnings".into(), json!(a.warnings));
    m
}

fn inputs_json(i: &Inputs) -> Value {
    json!({"w1": i.w1, "w2": i.w2, "environment": i.env, "kp": i.g.kp, "kv": i.g.kv})
}

/// The JSON object of `testbench design --format json`.
pub fn design_json(d: &Design, inputs: &Inputs) -> Value {
    let mut m = analysis_json(&d.analysis);
    m.insert(
        "route".into(),
        json!(match d.route {
            Route::Exact => "exact",
            Route::Paper { .. } => "paper",
        }),
    );
    m.insert("q".into(), json!(d.q));
    m.insert("q1".into(), json!(d.q1));
    m.insert("lambda_opt".into(), json!(d.lambda_opt));
    m.insert("lambda_exact".into(), json!(d.lambda_exact));
    m.insert("lambda_paper".into(), json!(d.lambda_paper));
    m.insert("rolloff".into(), json!({"k": d.k, "tau": d.tau}));
    m.insert(
        "interpolation_points".into(),
        json!(d
            .interpolation_points
            .iter()
            .map(|z| [z.re, z.im])
            .collect::<Vec<_>>()),
    );
    m.insert("inputs".into(), inputs_json(inputs));
    Value::Object(m)
}

/// The JSON object of `testbench analyze --format json`.
pub fn analysis_json_report(a: &Analysis, inputs: &Inputs) -> Value {
    let mut m = analysis_json(a);
    m.insert("q".into(), json!(a.q));
    m.insert("inputs".into(), inputs_json(inputs));
    Value::Object(m)
}

fn zpk_block(out: &mut String, name: &str, tf: &Tf) {
    let _ = writeln!(out, "{name} = {tf}");
    let list = |v: &[num_complex::Complex64]| {
        if v.is_empty() {
            return "none".to_string();
        }
        let mut v = v.to_vec();
        v.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
        v.iter()
            .map(|z| complex6(*z))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(out, "    gain  {}", sig6(tf.gain));
    let _ = writeln!(out, "    zeros {}", list(&tf.zeros));
    let _ = writeln!(out, "    poles {}", list(&tf.poles));
}

fn omega_text(w: f64) -> String {
    if w.is_infinite() {
        "inf".into()
    } else {
        sig6(w)
    }
}

fn analysis_text(out: &mut String, a: &Analysis) {
    let _ = writeln!(out, "\nconditions (of the H above, nominal environment):");
    let _ = writeln!(
        out,
        "  {:<52} {:>10} {:>12} {:>6}  verdict",
        "condition", "value", "omega rad/s", "bound"
    );
    for r in a.conditions.rows() {
        let verdict = match (r.pass, r.force) {
            (true, _) => "pass",
            (false, true) => "FAIL",
            (false, false) => "fail (position control only)",
        };
        let _ = writeln!(
            out,
            "  {:<52} {:>10} {:>12} {:>6}  {verdict}",
            r.name,
            sig6(r.peak.value),
            omega_text(r.peak.omega),
            r.bound,
        );
    }
    let _ = writeln!(
        out,
        "\nS_ff(0) = {} (static force error per unit step)",
        sig6(a.s_ff_dc)
    );
    let poles: Vec<String> = a.closed_loop_poles.iter().map(|z| complex6(*z)).collect();
    let _ = writeln!(out, "closed-loop poles: {}", poles.join(", "));
    let _ = writeln!(
        out,
        "nominal loop: {}",
        if a.stable {
            "internally stable"
        } else {
            "UNSTABLE"
        }
    );
    for w in &a.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
}

fn inputs_text(out: &mut String, i: &Inputs) {
    let _ = writeln!(out, "W1 = {}", i.w1);
    let _ = writeln!(out, "W2 = {}", i.w2);
    let _ = writeln!(
        out,
        "E  = M_E s^2 + C_E s + K_E, M_E = {} kg, C_E = {} N s/m, K_E = {} N/m",
        sig6(i.env.mass),
        sig6(i.env.damping),
        sig6(i.env.stiffness)
    );
    let _ = writeln!(out, "G  = s^2 + {} s + {}", sig6(i.g.kv), sig6(i.g.kp));
}

/// The text report of `testbench design`.
pub fn design_text(d: &Design, inputs: &Inputs) -> String {
    let mut out = String::new();
    inputs_text(&mut out, inputs);
    let route = match d.route {
        Route::Exact => {
            "exact optimum (Nevanlinna-Pick on every right-half-plane pole of U1)".to_string()
        }
        Route::Paper { cancel_tol } => format!(
            "paper's simplification (pole-zero pairs of U1 within {} cancelled)",
            sig6(cancel_tol)
        ),
    };
    let _ = writeln!(out, "\nroute: {route}");
    let pts: Vec<String> = d
        .interpolation_points
        .iter()
        .map(|z| complex6(*z))
        .collect();
    let _ = writeln!(out, "interpolation points: {}", pts.join(", "));
    let _ = writeln!(out, "lambda_opt = {}", sig6(d.lambda_opt));
    match d.lambda_paper {
        Some(lp) if d.route == Route::Exact => {
            let _ = writeln!(out, "  (paper's route: lambda = {})", sig6(lp));
        }
        Some(_) => {
            let _ = writeln!(
                out,
                "  (exact optimum: lambda = {}; the simplification costs {})",
                sig6(d.lambda_exact),
                sig6(d.lambda_opt - d.lambda_exact)
            );
        }
        None => {}
    }
    let _ = writeln!(out);
    zpk_block(&mut out, "Q  (formal, eq 29)", &d.q);
    zpk_block(
        &mut out,
        &format!("Q1 (Q/(tau s + 1)^k, tau = {}, k = {})", sig6(d.tau), d.k),
        &d.q1,
    );
    zpk_block(&mut out, "H  (Q1/(1 - P Q1), eq 30)", &d.h);
    analysis_text(&mut out, &d.analysis);
    out
}

/// The text report of `testbench analyze`.
pub fn analysis_text_report(a: &Analysis, inputs: &Inputs) -> String {
    let mut out = String::new();
    inputs_text(&mut out, inputs);
    let _ = writeln!(out);
    zpk_block(&mut out, "H", &a.h);
    zpk_block(&mut out, "Q  (H/(1 + P H), eq 10)", &a.q);
    analysis_text(&mut out, a);
    out
}

/// The envelope lines of `testbench analyze`.
pub fn envelope_text(
    stiffness: &crate::robust::envelope::Envelope,
    damping: &crate::robust::envelope::Envelope,
    sampling: &crate::robust::sampled::Sampling,
    ranges: &crate::robust::envelope::SearchRanges,
) -> String {
    let iv = |i: &Option<crate::robust::envelope::Interval>, r: (f64, f64)| match i {
        None => "nowhere (not at the nominal)".to_string(),
        Some(i) => i.text(r, sig6),
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\nenvelopes around the nominal (other parameters nominal; sampled at {} Hz{}):",
        sig6(1.0 / sampling.period),
        if sampling.delay {
            ", one-period delay"
        } else {
            ""
        }
    );
    for (name, unit, e, r) in [
        ("stiffness", "N/m", stiffness, ranges.stiffness),
        ("damping", "N s/m", damping, ranges.damping),
    ] {
        let _ = writeln!(
            out,
            "  {name} ({unit}, searched {}..{}): W2 set guarantees {}, continuous loop stable on {}, sampled loop stable on {}",
            sig6(r.0),
            sig6(r.1),
            iv(&e.guaranteed, r),
            iv(&e.linear_stable, r),
            iv(&e.sampled_stable, r)
        );
    }
    out
}
