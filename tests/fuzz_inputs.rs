//! A bounded mutation fuzzer over the two text inputs a user writes by hand beside the
//! scenario: URDF and transfer functions. It runs in the README's test command, a fixed
//! number of seeded mutants each, so that it is the same on every run: each mutant must
//! give an answer (a model or an error), never a panic, and never hang. The coverage-guided
//! targets in `fuzz/` go further for as long as one runs them (docs/reliability.md).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc;
use std::time::Duration;
use testbench::lti::{hinf_norm, parse_tf};
use testbench::model::Arm;

/// Mutants per seed text.
const MUTANTS: usize = 20_000;

/// Longest wait for one mutant's answer before the fuzzer calls it a hang (far above
/// any answer's time: a hang detector, not a timing test).
const HANG: Duration = Duration::from_secs(60);

/// Pieces of the inputs' languages that a mutation splices in.
const URDF_TOKENS: &[&str] = &[
    "<joint name=\"j1\" type=\"revolute\">",
    "<parent link=\"link2\"/>",
    "<child link=\"base_link\"/>",
    "<parent link=\"ee\"/>",
    "type=\"continuous\"",
    "type=\"prismatic\"",
    "type=\"floating\"",
    "<mimic joint=\"j1\" multiplier=\"-1\"/>",
    "<mass value=\"",
    "1e308",
    "-1e308",
    "NaN",
    "inf",
    "0",
    "-0",
    "1e-320",
    "<axis xyz=\"0 0 0\"/>",
    "<origin xyz=\"nan 0 0\" rpy=\"0 1e300 0\"/>",
    "<inertia ixx=\"-1\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>",
    "<limit lower=\"1\" upper=\"-1\" effort=\"0\" velocity=\"0\"/>",
    "<mesh filename=\"package://nowhere/x.stl\"/>",
    "<box size=\"0 0 0\"/>",
    "<sphere radius=\"-1\"/>",
    "</link>",
    "</joint>",
    "<link name=\"link1\"/>",
    "\"",
    "<",
    ">",
    "/>",
];

const TF_TOKENS: &[&str] = &[
    "s",
    "(",
    ")",
    "^",
    "^2",
    "*",
    "/",
    "+",
    "-",
    "1e300",
    "1e-300",
    "1e308",
    "0",
    "0.0",
    "NaN",
    "inf",
    "e",
    ".",
    "((",
    "))",
    "s^100",
    "1/(s-1e200)",
    " ",
];

/// A mutant of `seed`: one to four deletions, duplications or splices of a token.
fn mutate(seed: &str, tokens: &[&str], rng: &mut ChaCha8Rng) -> String {
    let mut text: Vec<char> = seed.chars().collect();
    for _ in 0..rng.random_range(1..=4) {
        let n = text.len();
        let at = rng.random_range(0..=n);
        match rng.random_range(0..3) {
            0 if n > 0 => {
                let end = (at + rng.random_range(1..=16)).min(n);
                text.drain(at.min(end)..end);
            }
            1 if n > 0 => {
                let from = rng.random_range(0..n);
                let end = (from + rng.random_range(1..=64)).min(n);
                let piece: Vec<char> = text[from..end].to_vec();
                text.splice(at..at, piece);
            }
            _ => {
                let token = tokens[rng.random_range(0..tokens.len())];
                text.splice(at..at, token.chars());
            }
        }
    }
    text.into_iter().collect()
}

/// Runs `check` on every mutant of every seed on a thread of its own and fails on the
/// first panic or hang, naming the mutant.
fn fuzz(name: &str, seeds: Vec<String>, tokens: &'static [&'static str], check: fn(&str)) {
    let (done, answers) = mpsc::channel::<Result<(), String>>();
    let (sent, current) = mpsc::channel::<String>();
    let worker = std::thread::spawn(move || {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        for seed in &seeds {
            for _ in 0..MUTANTS {
                let text = mutate(seed, tokens, &mut rng);
                sent.send(text.clone()).unwrap();
                let outcome = catch_unwind(AssertUnwindSafe(|| check(&text)))
                    .map_err(|_| format!("panicked on:\n{text}"));
                done.send(outcome).unwrap();
            }
        }
    });
    let mut count = 0;
    while let Ok(text) = current.recv() {
        match answers.recv_timeout(HANG) {
            Ok(Ok(())) => count += 1,
            Ok(Err(panic)) => panic!("{name}: {panic}"),
            Err(_) => panic!("{name}: no answer within {HANG:?} on:\n{text}"),
        }
    }
    worker.join().unwrap();
    assert!(count >= MUTANTS, "{name}: {count} mutants");
}

fn read(path: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

/// URDF text through the loader and, when it loads, the model's kinematics and dynamics
/// at zero: errors are answers, panics are not.
fn urdf(text: &str) {
    if let Ok(arm) = Arm::from_urdf_str(text, None, "fuzz.urdf") {
        let q = vec![0.0; arm.dof()];
        let _ = arm.mass_matrix(&q);
        let _ = arm.jacobian(&q);
        let _ = arm.inverse_dynamics(&q, &q, &q);
    }
}

/// Transfer-function text through the parser and, when it parses, what the design core
/// does with user input.
fn transfer_function(text: &str) {
    if let Ok(tf) = parse_tf(text) {
        let _ = tf.freq(1.0);
        if tf.is_proper() && tf.is_stable() && tf.poles.len() < 12 {
            let _ = hinf_norm(&tf);
        }
    }
}

#[test]
fn mutated_urdf_gives_a_model_or_an_error() {
    let seeds = vec![read("assets/planar3.urdf"), read("assets/ur5e_like.urdf")];
    fuzz("urdf", seeds, URDF_TOKENS, urdf);
}

#[test]
fn mutated_transfer_functions_give_a_value_or_an_error() {
    let seeds = [
        "2.79141 (s + 1.38506) (s + 10) (s + 40)^2 / ((s - 0.01212) (s + 2.28354) (s + 475.35) (s + 1527.2))",
        "(0.5s+0.5)/(s+0.01)",
        "(1.2s+1)/(s+10)",
        "0.2/s",
    ];
    fuzz(
        "transfer function",
        seeds.iter().map(|s| s.to_string()).collect(),
        TF_TOKENS,
        transfer_function,
    );
}
