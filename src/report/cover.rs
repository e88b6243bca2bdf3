//! What `testbench cover` prints: the box, the weight that covers it, and whether a
//! compensator can meet robust performance for it.

use crate::lti::tf::sig6;
use crate::lti::Tf;
use crate::robust::cover::{BoundPoint, Cover, PerformanceLimit, Uncertainty};
use crate::robust::{Design, Environment, SynthesisError};
use std::fmt::Write;

/// A cover and what follows from it for the scenario's design.
pub struct CoverReport<'a> {
    /// What is covered.
    pub uncertainty: &'a Uncertainty,
    /// The fitted weight.
    pub cover: &'a Cover,
    /// The scenario's `W1` and the necessary condition for the box, when it synthesises.
    pub performance: Option<(&'a Tf, PerformanceLimit)>,
    /// The synthesis with the cover as `W2`, when the scenario synthesises.
    pub design: Option<&'a Result<Design, SynthesisError>>,
}

fn corner(e: &Environment) -> String {
    format!(
        "K_E = {} N/m, C_E = {} N s/m, M_E = {} kg",
        sig6(e.stiffness),
        sig6(e.damping),
        sig6(e.mass)
    )
}

fn omega(w: f64) -> String {
    if w.is_finite() {
        format!("{} rad/s", sig6(w))
    } else {
        "infinite frequency".into()
    }
}

fn point(p: &BoundPoint) -> String {
    format!(
        "{} at {} (corner {})",
        sig6(p.value),
        omega(p.omega),
        corner(&p.corner)
    )
}

impl CoverReport<'_> {
    /// Whether the report ends in a design that meets robust performance (exit 0).
    pub fn holds(&self) -> bool {
        match self.design {
            None => true,
            Some(Ok(d)) => robust_performance(d),
            Some(Err(_)) => false,
        }
    }

    /// The report as text.
    pub fn text(&self) -> String {
        let (u, c) = (self.uncertainty, self.cover);
        let bx = &u.bx;
        let range = |(lo, hi): (f64, f64)| format!("[{}, {}]", sig6(lo), sig6(hi));
        let mut out = String::new();
        let _ = writeln!(out, "nominal   {}", corner(&u.nominal));
        let _ = writeln!(
            out,
            "box       K_E in {} N/m, C_E in {} N s/m, M_E in {} kg",
            range(bx.stiffness),
            range(bx.damping),
            range(bx.mass)
        );
        let _ = writeln!(
            out,
            "delay     up to {} ms between force and torque (the controller's hold and delay)",
            sig6(u.delay * 1e3)
        );
        let _ = writeln!(
            out,
            "bound     max |E_k e^(-s d)/E - 1| over the box and the delay peaks at {}",
            point(&c.bound_peak)
        );
        let _ = writeln!(
            out,
            "W2        order {}, margin {}: W2 = {}",
            c.order, c.margin, c.w2
        );
        let _ = writeln!(
            out,
            "          tightest where the bound is {}; on average {:.3} dB above the bound",
            point(&c.tightest),
            c.mean_excess_db
        );
        if let Some((w1, limit)) = &self.performance {
            self.performance_lines(&mut out, w1, limit);
        }
        if let Some(design) = self.design {
            design_lines(&mut out, design);
        }
        out
    }

    fn performance_lines(&self, out: &mut String, w1: &Tf, limit: &PerformanceLimit) {
        let _ = writeln!(out, "W1        {w1}");
        let at = &limit.at;
        if limit.impossible() {
            let _ = writeln!(
                out,
                "impossible at {}: |W1| = {} there, and the corner {} is |E_k/E - 1| = {} from the nominal.\n  \
                 Since S + T = 1, |W1 S| + |W2 T| >= min(|W1|, |W2|) >= 1 there for every H: no compensator\n  \
                 meets robust performance (eq 17) for this box. Narrow the box in that corner's parameters,\n  \
                 or ask less of W1 at that frequency. Robust stability alone is always possible (H = 0 gives T = 0).",
                omega(at.omega),
                sig6(limit.w1),
                corner(&at.corner),
                sig6(at.value)
            );
        } else {
            let _ = writeln!(
                out,
                "necessary max min(|W1|, bound) = {} < 1 at {}: the box does not rule robust performance out",
                sig6(limit.value()),
                omega(at.omega)
            );
        }
    }
}

/// Whether a design meets robust performance (eq 17) with a stable nominal loop.
fn robust_performance(d: &Design) -> bool {
    d.analysis.conditions.psi.value < 1.0 && d.analysis.stable
}

fn design_lines(out: &mut String, design: &Result<Design, SynthesisError>) {
    match design {
        Ok(d) => {
            let c = &d.analysis.conditions;
            let holds = robust_performance(d);
            let _ = writeln!(out, "H         {}", d.h);
            let _ = writeln!(
                out,
                "design    lambda = {:.6}, ||W2 Tff|| = {:.6}, Psi = {:.6} at {}: {}",
                d.lambda_opt,
                c.w2_t_ff.value,
                c.psi.value,
                omega(c.psi.omega),
                if holds {
                    "robust performance holds for every environment of the box"
                } else {
                    "robust performance is NOT met"
                }
            );
        }
        Err(e) => {
            let _ = writeln!(out, "design    {e}");
        }
    }
}
