#!/usr/bin/env bash
# The MuJoCo peer comparison: a scratch venv with MuJoCo (PyPI), the release build, and
# benches/mujoco/peer.py (arguments pass through: --rounds N --cases N).
set -euo pipefail
cd "$(dirname "$0")/../.."
venv=${VENV:-${TMPDIR:-/tmp}/testbench-mujoco-venv}
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q -r benches/mujoco/requirements.txt
cargo build --release --quiet
bin=$(cargo metadata --format-version 1 --no-deps |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/testbench
# MuJoCo writes MUJOCO_LOG.TXT into the working folder: run it in a scratch one
root=$PWD
scratch=$(mktemp -d)
cd "$scratch"
"$venv/bin/python" "$root/benches/mujoco/peer.py" --testbench "$bin" "$@"
echo "MuJoCo's log, if it wrote one: $scratch"
