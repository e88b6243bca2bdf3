//! The Cartesian impedance controller against its statics: at rest in contact, its spring
//! reports `K (x_d - x)` (the control law) and the contact force equals the desired force
//! plus that spring's pull (the arm's torque balance through the plant), on a soft and a
//! stiff environment of `scenarios/impedance_sweep.ron`; and the feed-forward and the
//! spring's target offset give the same rest force, as the statics say.

mod common;

use common::rest_of_case;
use std::collections::HashMap;

/// The translational stiffness of `scenarios/impedance_sweep.ron`, N/m.
const K: f64 = 1000.0;

/// The last row of case `case`'s trace from `scenarios/impedance_sweep.ron` with `edit`
/// applied (a `(from, to)` replacement).
fn rest(case: usize, edit: (&str, &str)) -> HashMap<String, f64> {
    let edits: &[(&str, &str)] = if edit.0.is_empty() { &[] } else { &[edit] };
    rest_of_case("impedance_sweep", edits, case)
}

#[test]
fn at_rest_the_contact_force_is_the_desired_force_plus_the_springs_pull() {
    // case 0: K_E = 5.2e4 N/m, the softest of the sweep's first cases; case 1: 9.7e5 N/m
    for case in [0, 1] {
        let row = rest(case, ("", ""));
        let (x, x_d, f_s, f_d) = (row["x"], row["x_d"], row["f_s"], row["f_d"]);
        let spring = row["c_spring_force"];
        assert!(
            (spring - K * (x_d - x)).abs() < 1e-6,
            "case {case}: spring {spring} N, K (x_d - x) {} N",
            K * (x_d - x)
        );
        assert!(
            (f_s - (f_d + spring)).abs() < 1e-6,
            "case {case}: contact force {f_s} N, f_d + spring {} N",
            f_d + spring
        );
    }
}

#[test]
fn the_feedforward_and_the_springs_target_offset_rest_on_the_same_balance() {
    // with the feed-forward the spring holds the pose at contact and f_d is added; without
    // it the spring's target lies f_d / K beyond that pose. Either way the rest force is
    // f_d + K (x_d - x), x_d the reference depth held at contact
    let with = rest(0, ("", ""));
    let without = rest(0, ("force_feedforward: true", "force_feedforward: false"));
    for (row, spring_carries_f_d) in [(&with, false), (&without, true)] {
        let pull = K * (row["x_d"] - row["x"]);
        let spring = row["c_spring_force"];
        let expected_spring = if spring_carries_f_d {
            row["f_d"] + pull
        } else {
            pull
        };
        assert!((spring - expected_spring).abs() < 1e-6, "{row:?}");
        assert!((row["f_s"] - (row["f_d"] + pull)).abs() < 1e-6, "{row:?}");
    }
    assert!(
        (with["f_s"] - without["f_s"]).abs() < 0.02 * with["f_d"],
        "feed-forward {} N, spring offset {} N",
        with["f_s"],
        without["f_s"]
    );
}
