#!/usr/bin/env python3
"""Writes assets/panda_like.urdf and its press tool's mesh, assets/meshes/press_tool.stl.

The arm is the Franka Emika Panda as published: the joint frames of Franka's kinematic
parameters (d1 = 0.333, d3 = 0.316, a4 = 0.0825, a5 = -0.0825, d5 = 0.384, a7 = 0.088,
flange 0.107 m), its joint limits, and the identified link masses, centres of mass and
inertias that the BSD-licensed panda.urdf of example-robot-data carries. Collision
shapes for the links are spheres of our own (only the tool touches the environment);
the torque and speed limits are Franka's (87 N m and 2.175 rad/s for joints 1-4,
12 N m and 2.61 rad/s for 5-7); the hand is replaced by a press tool: a 0.5 kg cylinder of radius 2 cm with a faceted
hemispherical tip, generated here as a convex mesh.

    python3 scripts/make_panda_like.py
"""
import math
import struct
from pathlib import Path

ASSETS = Path(__file__).resolve().parents[1] / "assets"
HALF_PI = math.pi / 2
# name, origin xyz, origin rpy, limits, mass, com, (ixx, ixy, ixz, iyy, iyz, izz)
JOINTS = [
    ("1", (0, 0, 0.333), (0, 0, 0), (-2.8973, 2.8973), 4.970684, (0.003875, 0.002081, -0.04762),
     (0.70337, -0.000139, 0.006772, 0.70661, 0.019169, 0.009117)),
    ("2", (0, 0, 0), (-HALF_PI, 0, 0), (-1.7628, 1.7628), 0.646926, (-0.003141, -0.02872, 0.003495),
     (0.007962, -0.003925, 0.010254, 0.02811, 0.000704, 0.025995)),
    ("3", (0, -0.316, 0), (HALF_PI, 0, 0), (-2.8973, 2.8973), 3.228604, (0.027518, 0.039252, -0.066502),
     (0.037242, -0.004761, -0.011396, 0.036155, -0.012805, 0.01083)),
    ("4", (0.0825, 0, 0), (HALF_PI, 0, 0), (-3.0718, -0.0698), 3.587895, (-0.05317, 0.104419, 0.027454),
     (0.025853, 0.007796, -0.001332, 0.019552, 0.008641, 0.028323)),
    ("5", (-0.0825, 0.384, 0), (-HALF_PI, 0, 0), (-2.8973, 2.8973), 1.225946, (-0.011953, 0.041065, -0.038437),
     (0.035549, -0.002117, -0.004037, 0.029474, 0.000229, 0.008627)),
    ("6", (0, 0, 0), (HALF_PI, 0, 0), (-0.0175, 3.7525), 1.666555, (0.060149, -0.014117, -0.010517),
     (0.001964, 0.000109, -0.001158, 0.004354, 0.000341, 0.005433)),
    ("7", (0.088, 0, 0), (HALF_PI, 0, 0), (-2.8973, 2.8973), 0.735522, (0.010517, -0.004252, 0.061597),
     (0.012516, -0.000428, -0.001196, 0.010027, -0.000741, 0.004815)),
]
RADIUS, LENGTH, TOOL_MASS, FACETS = 0.02, 0.06, 0.5, 16


def fmt(v):
    return " ".join(repr(float(x)) for x in v)


def inertial(com, mass, inertia):
    """A URDF <inertial> element: centre of mass, mass, (ixx, ixy, ixz, iyy, iyz, izz)."""
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    return f'''    <inertial>
      <origin xyz="{fmt(com)}" rpy="0 0 0"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>
    </inertial>'''


def tool_mesh():
    """A convex cylinder along +z from 0 to LENGTH with a faceted hemispherical tip."""
    rings = [(RADIUS, 0.0), (RADIUS, LENGTH)]
    for lat in (30, 60):
        a = math.radians(lat)
        rings.append((RADIUS * math.cos(a), LENGTH + RADIUS * math.sin(a)))
    vertices = [(r * math.cos(2 * math.pi * k / FACETS), r * math.sin(2 * math.pi * k / FACETS), z)
                for r, z in rings for k in range(FACETS)]
    top, tip = len(vertices), len(vertices) + 1
    vertices += [(0.0, 0.0, 0.0), (0.0, 0.0, LENGTH + RADIUS)]
    tris = []
    for k in range(FACETS):
        n = (k + 1) % FACETS
        tris.append((top, n, k))  # the flange face, facing -z
        for ring in range(len(rings) - 1):
            a, b = ring * FACETS, (ring + 1) * FACETS
            tris += [(a + k, a + n, b + n), (a + k, b + n, b + k)]
        last = (len(rings) - 1) * FACETS
        tris.append((last + k, last + n, tip))
    return vertices, tris


def write_stl(path, vertices, tris):
    out = bytearray(80) + struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0)
        for i in t:
            out += struct.pack("<3f", *vertices[i])
        out += struct.pack("<H", 0)
    path.write_bytes(bytes(out))


def urdf():
    links = ['  <link name="panda_link0">\n    <collision><geometry><cylinder radius="0.08" length="0.1"/></geometry>'
             '<origin xyz="0 0 0.05" rpy="0 0 0"/></collision>\n  </link>']
    parent = "panda_link0"
    for name, xyz, rpy, (lo, hi), mass, com, inertia in JOINTS:
        link = f"panda_link{name}"
        links.append(f'''  <joint name="panda_joint{name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{link}"/>
    <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>
    <axis xyz="0 0 1"/>
    <limit lower="{lo}" upper="{hi}" effort="{87 if int(name) <= 4 else 12}" velocity="{2.175 if int(name) <= 4 else 2.61}"/>
  </joint>
  <link name="{link}">
{inertial(com, mass, inertia)}
    <collision><geometry><sphere radius="0.06"/></geometry></collision>
  </link>''')
        parent = link
    i_radial = TOOL_MASS * (3 * RADIUS ** 2 + LENGTH ** 2) / 12
    i_axial = TOOL_MASS * RADIUS ** 2 / 2
    links.append(f'''  <joint name="panda_flange" type="fixed">
    <parent link="panda_link7"/>
    <child link="press_tool"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="press_tool">
{inertial((0, 0, LENGTH / 2), TOOL_MASS, (i_radial, 0, 0, i_radial, 0, i_axial))}
    <collision><geometry><mesh filename="meshes/press_tool.stl"/></geometry></collision>
  </link>
  <joint name="press_tool_tip" type="fixed">
    <parent link="press_tool"/>
    <child link="tcp"/>
    <origin xyz="0 0 {LENGTH + RADIUS}" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>''')
    header = "<!-- written by scripts/make_panda_like.py: see its docstring for the sources -->"
    return f'<?xml version="1.0"?>\n{header}\n<robot name="panda_like">\n' + "\n".join(links) + "\n</robot>\n"


if __name__ == "__main__":
    write_stl(ASSETS / "meshes" / "press_tool.stl", *tool_mesh())
    (ASSETS / "panda_like.urdf").write_text(urdf())
