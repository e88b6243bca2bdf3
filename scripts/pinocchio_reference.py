#!/usr/bin/env python3
"""Writes tests/fixtures/pinocchio_robots.json: Pinocchio's mass matrix, bias, tool
Jacobian and tool pose for example-robot-data's Panda (with its hand) and UR5, as
shipped, the joints off the path to the tool locked at 0. tests/real_robots.rs compares
`testbench arm` with it.

    python3 -m venv /tmp/pin && /tmp/pin/bin/pip install pin==4.1.0 example-robot-data==6.0.0
    /tmp/pin/bin/python scripts/pinocchio_reference.py > tests/fixtures/pinocchio_robots.json

bias is Pinocchio's nonlinear effects (Coriolis, centrifugal, gravity 9.81 along -z) plus
the URDF's joint damping times qd, which the testbench's bias includes.
"""
import json
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

SHARE = Path(sys.prefix).glob("lib/python3*/site-packages/cmeel.prefix/share/example-robot-data")
ROOT = next(SHARE)
ROBOTS = [
    ("robots/panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    ("robots/ur_description/urdf/ur5_robot.urdf", "tool0"),
]


def reduced(urdf, tool):
    """The model with every joint off the root-to-tool path locked at 0."""
    model = pin.buildModelFromUrdf(str(ROOT / urdf))
    frame = model.getFrameId(tool)
    on_path, j = set(), model.frames[frame].parentJoint
    while j > 0:
        on_path.add(j)
        j = model.parents[j]
    lock = [j for j in range(1, model.njoints) if j not in on_path]
    return pin.buildReducedModel(model, lock, pin.neutral(model)) if lock else model


def main():
    out = {"pinocchio": pin.__version__, "robots": []}
    for urdf, tool in ROBOTS:
        model = reduced(urdf, tool)
        data = model.createData()
        frame = model.getFrameId(tool)
        rng = np.random.default_rng(7)
        states = []
        for _ in range(2):
            q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit) * 0.8
            qd = rng.uniform(-1.0, 1.0, model.nv)
            m = pin.crba(model, data, q)
            m = np.triu(m) + np.triu(m, 1).T
            bias = pin.nonLinearEffects(model, data, q, qd) + model.damping * qd
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)
            jac = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
            pose = data.oMf[frame]
            states.append({
                "q": q.tolist(), "qd": qd.tolist(),
                "mass_matrix": m.tolist(), "bias": bias.tolist(), "jacobian": jac.tolist(),
                "tool_translation": pose.translation.tolist(), "tool_rotation": pose.rotation.tolist(),
            })
        out["robots"].append({"urdf": urdf, "tool": tool, "joints": list(model.names)[1:], "states": states})
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
