#!/usr/bin/env python3
"""Writes tests/fixtures/mesh_reference.json: every visual and collision mesh of
example-robot-data's Panda, UR5 and UR10 as trimesh reads it (an independent loader:
COLLADA through pycollada, its node transforms and unit applied; STL as stored), each
file's triangle count, surface area and bounding box. tests/real_robots.rs reads the same
files with the testbench and compares.

    python3 -m venv /tmp/tm && /tmp/tm/bin/pip install trimesh==5.2.5 pycollada==0.9.3 \\
        example-robot-data==6.0.0
    /tmp/tm/bin/python scripts/mesh_reference.py > tests/fixtures/mesh_reference.json

The testbench keeps a mesh's coordinates as the f32 its loader reads, so the reference's
vertices are rounded to f32 before the area and the box are taken (in f64).
"""
import json
import re
import sys
from pathlib import Path

import numpy as np
import trimesh

SHARE = Path(sys.prefix).glob("lib/python3*/site-packages/cmeel.prefix/share/example-robot-data")
ROOT = next(SHARE)
URDFS = [
    "robots/panda_description/urdf/panda.urdf",
    "robots/ur_description/urdf/ur5_robot.urdf",
    "robots/ur_description/urdf/ur10_robot.urdf",
]


def files():
    """Every mesh the URDFs name, relative to the package's share folder."""
    seen = []
    for urdf in URDFS:
        text = (ROOT / urdf).read_text()
        for uri in re.findall(r'filename="package://example-robot-data/([^"]+)"', text):
            if uri not in seen:
                seen.append(uri)
    return seen


def measure(path):
    mesh = trimesh.load(str(path), force="mesh", process=False)
    vertices = np.asarray(mesh.vertices, dtype=np.float32).astype(np.float64)
    faces = np.asarray(mesh.faces)
    t = vertices[faces]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum()
    used = vertices[np.unique(faces)]
    return {
        "file": str(path.relative_to(ROOT)),
        "triangles": int(len(faces)),
        "area": float(area),
        "min": used.min(axis=0).tolist(),
        "max": used.max(axis=0).tolist(),
    }


json.dump(
    {
        "loader": f"trimesh {trimesh.__version__}",
        "meshes": [measure(ROOT / f) for f in files()],
    },
    sys.stdout,
    indent=1,
)
print()
