#!/usr/bin/env bash
# The cost of each way of bringing a controller, on the same 16 environments
# (python_force_pi's: K_E log-uniform 3e4..1e6 N/m, seed 7), each timed by `testbench
# bench` (medians of 3 on one thread and on all): the paper's controller built in, the
# Rust port against the library, the Python program over the protocol (per case and
# batched), and the same law as an FMU, isolated and in process. docs/controller.md
# gives the table.
#
#   scripts/controller-cost.sh        # after cargo build --release --examples
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}/release"
python3 examples/fmu/build.py >/dev/null
sed -e 's|^    name: "fmu_force_pi",|    name: "fmu_force_pi_in_process",\n    folder: "..",|' \
    -e 's|outputs: \["tau"\],|outputs: ["tau"],\n        isolated: false,|' \
    examples/fmu/force_pi.ron >examples/fmu/build/force_pi_in_process.ron
bench() { echo "== $1"; shift; "$@" --reps 3 | grep -E "^ +[0-9]+ "; }
bench "built in: the paper's controller (stiffness_sweep, 16 cases)" \
  "$target/testbench" bench scenarios/stiffness_sweep.ron --cases 16
bench "Rust against the library (examples/rust_controller.rs)" \
  "$target/examples/rust_controller" bench scenarios/python_force_pi.ron
bench "a program per case (examples/controllers/force_pi.py)" \
  "$target/testbench" bench scenarios/python_force_pi.ron
bench "a batched program (examples/controllers/force_pi_batch.py, NumPy)" \
  "$target/testbench" bench examples/controllers/force_pi_batch.ron
bench "an FMU, isolated (examples/fmu/force_pi.ron)" \
  "$target/testbench" bench examples/fmu/force_pi.ron
bench "an FMU, in process" \
  "$target/testbench" bench examples/fmu/build/force_pi_in_process.ron
