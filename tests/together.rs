//! Cases in one Rapier world give, bit for bit, what each gives in a world of its own: on
//! the bundled scenarios (friction, a tilted surface, mesh tools, sensor noise), and with
//! a case that diverges and leaves the world early.

use std::path::Path;
use testbench::run::{Case, CaseOutcome, Member, Plan, Stopped, Watch};

fn plan_of(path: &Path) -> Plan {
    Plan::new(testbench::scenario::load(path).unwrap()).unwrap()
}

/// Every value of an outcome, the trace's included, as text that differs when a bit does
/// (`{:?}` writes the shortest decimal that reads back as the same f64).
fn text(o: &Result<CaseOutcome, Stopped>) -> String {
    format!("{o:?}")
}

/// Cases `indices` of `plan`, alone and together in one world.
fn alone_and_together(plan: &Plan, indices: &[usize]) -> (Vec<String>, Vec<String>) {
    let watch = Watch::default();
    let alone = indices
        .iter()
        .map(|&i| text(&Case::new(plan, i).simulate(true, &watch, None)))
        .collect();
    let members = indices
        .iter()
        .map(|&i| Member {
            case: Case::new(plan, i),
            trace: true,
            watch: Watch::default(),
            tap: None,
        })
        .collect();
    let together = Case::simulate_together(members).iter().map(text).collect();
    (alone, together)
}

#[test]
fn cases_in_one_world_give_what_they_give_alone() {
    for name in [
        "stiffness_sweep",
        "surface_position",
        "sensor_imperfections",
        "panda_press",
        "ur5e_press",
    ] {
        let plan = plan_of(&Path::new("scenarios").join(format!("{name}.ron")));
        let indices: Vec<usize> = (0..plan.cases.min(8)).collect();
        let (alone, together) = alone_and_together(&plan, &indices);
        for ((i, a), t) in indices.iter().zip(&alone).zip(&together) {
            assert!(a == t, "{name} case {i}: alone and together differ");
        }
        assert!(
            alone.iter().all(|a| a.contains("rows")),
            "{name}: traces kept"
        );
    }
}

#[test]
fn a_diverging_case_leaves_the_world_and_the_others_step_on_unchanged() {
    let text = std::fs::read_to_string("tests/fixtures/diverging.ron").unwrap();
    let path = Path::new("tests/fixtures/diverging.ron");
    let plan = Plan::new(testbench::scenario::from_text(text, path).unwrap()).unwrap();
    let (alone, together) = alone_and_together(&plan, &[1, 0]);
    assert!(
        alone[0].contains("Diverged"),
        "case 1 diverges: {}",
        &alone[0][..200]
    );
    assert!(!alone[1].contains("Diverged"));
    assert_eq!(alone, together);
}
