#!/usr/bin/env python3
"""Cases per second of the testbench and of MuJoCo on the stiffness_sweep task, each at
the physics step it needs, from the same run (docs/performance.md).

    python3 benches/mujoco/peer.py [--rounds N] [--cases N] [--testbench BIN]

Needs `mujoco` (PyPI, 4.0.1 measured) in the running Python and gcc; benches/mujoco/run.sh
makes a scratch venv with it. MuJoCo runs the same arm (assets/planar3.urdf's masses,
inertias and lengths), the same 0.1 kg contact body on a slide joint of stiffness K_E, the
same cases (K_E from the testbench's own cases.csv), the testbench's controller and H (from
`testbench design`) in C (loop.c), at 1 kHz control. Its joint spring is explicit: the
0.1 kg body at 1e6 N/m needs omega_n dt < 2, so MuJoCo steps at 0.1 ms (and 0.05 ms once,
as its converged reference); the testbench at the control period, 1 ms.
"""
import argparse, csv, json, math, subprocess, sys, tempfile, time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "stiffness_sweep.ron"
DURATION, STEP = 9.0, 10.0

MJCF = """<mujoco model="planar3_press">
  <option timestep="{dt}" gravity="0 0 -9.81" integrator="Euler"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    <body name="link1" pos="0 0 0.8">
      <joint name="j1" type="hinge" axis="0 1 0"/>
      <inertial pos="0.2 0 0" mass="3" diaginertia="0.0013254545454545455 0.04921181818181819 0.04921181818181819"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03"/>
      <body name="link2" pos="0.4 0 0">
        <joint name="j2" type="hinge" axis="0 1 0"/>
        <inertial pos="0.2 0 0" mass="2" diaginertia="0.0006153846153846154 0.03167307692307692 0.03167307692307692"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.025"/>
        <body name="link3" pos="0.4 0 0">
          <joint name="j3" type="hinge" axis="0 1 0"/>
          <inertial pos="0.1 0 0" mass="1" diaginertia="0.00011045454545454546 0.004100984848484849 0.004100984848484849"/>
          <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.015"/>
          <geom name="ee" type="sphere" pos="0.2 0 0" size="0.02"/>
          <site name="ee" pos="0.2 0 0"/>
        </body>
      </body>
    </body>
    <body name="box" pos="{x:.17g} 0 {z:.17g}" gravcomp="1">
      <joint name="slide" type="slide" axis="0 0 1" stiffness="1e5" damping="0"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <geom name="box" type="box" size="0.05 0.05 0.02"/>
    </body>
  </worldbody>
  <contact><pair geom1="ee" geom2="box" condim="1" solref="{solref:.17g} 1" solimp="0.99 0.999 0.001 0.5 2"/></contact>
</mujoco>
"""


def compensator_sections(testbench):
    """H from `testbench design` (the scenario's weights), as Tustin first-order sections."""
    out = subprocess.run([testbench, "design", "--w1", "(0.5s+0.5)/(s+0.01)", "--w2", "(1.2s+1)/(s+10)",
                          "--env", "1e5", "--kp", "1600", "--kv", "80", "--tau", "0.001",
                          "--paper-route", "--format", "json"], check=True, capture_output=True, text=True)
    h = json.loads(out.stdout)["h"]
    assert all(abs(z[1]) == 0 for z in h["zeros"] + h["poles"]), "real zeros and poles only"
    c = 2.0 / 1e-3
    gain, sections = h["gain"], []
    for (z, _), (p, _) in zip(h["zeros"], h["poles"]):
        # (s - z)/(s - p) with s = c (1 - q)/(1 + q), q = z^-1
        gain *= (c - z) / (c - p)
        sections.append((1.0, -(c + z) / (c - z), -(c + p) / (c - p)))
    return f"{gain!r}" + "".join(f";{b0!r},{b1!r},{a1!r}" for b0, b1, a1 in sections)


def build(work):
    import mujoco
    pkg = Path(mujoco.__file__).parent
    lib = next(pkg.glob("libmujoco.so*"))
    exe = work / "loop"
    subprocess.run(["gcc", "-O2", "-o", str(exe), str(Path(__file__).with_name("loop.c")),
                    f"-I{pkg / 'include'}", str(lib), f"-Wl,-rpath,{pkg}", "-lm"], check=True)
    return exe


def mujoco_run(exe, work, dt, stiffness, sections):
    model = work / f"model_{dt}.xml"
    # the tool sphere's centre at q0 is (0.630779, 0, 0.404877); the surface 0.03 m below it
    model.write_text(MJCF.format(dt=dt, x=0.6307787, z=0.404877 - 0.02 - 0.03 - 0.02, solref=2 * dt))
    cases = "\n".join(repr(k) for k in stiffness)
    out = subprocess.run([str(exe), str(model), repr(dt), repr(DURATION), sections], input=cases,
                         check=True, capture_output=True, text=True).stdout.split("\n")
    rows = [l.split() for l in out if l.startswith("case ")]
    wall = float(next(l for l in out if l.startswith("wall")).split()[1])
    return [dict(first_contact=float(r[3]), force_rms=float(r[4]), steady_state=float(r[5])) for r in rows], wall


def testbench_run(testbench, work, cases, threads, extra=""):
    scenario = work / "stiffness_sweep.ron"
    text = SCENARIO.read_text().replace('"../assets', f'"{ROOT}/assets').replace("task: (", f"task: ({extra}", 1)
    scenario.write_text(text)
    start = time.perf_counter()
    subprocess.run([testbench, "run", str(scenario), "--cases", str(cases), "--threads", str(threads),
                    "--record", "None", "--quiet", "--out", str(work / "out")], check=True)
    wall = time.perf_counter() - start
    rows = list(csv.DictReader(open(work / "out" / "stiffness_sweep" / "cases.csv")))
    return [{k: float(r[k]) for k in ("stiffness", "first_contact", "force_rms", "steady_state")} for r in rows], wall


def testbench_speed(testbench, work, cases):
    """Cases per second of the simulation alone, one thread (`testbench bench`)."""
    out = subprocess.run([testbench, "bench", str(work / "stiffness_sweep.ron"), "--cases", str(cases),
                          "--threads", "1", "--reps", "1", "--format", "json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["timings"][0]["cases_per_s"]


def worst(a, b, key):
    return max(abs(x[key] - y[key]) for x, y in zip(a, b)) / STEP * 100


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--cases", type=int, default=16)
    ap.add_argument("--testbench", default=str(ROOT / "target" / "release" / "testbench"))
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="peer-"))
    exe, sections = build(work), compensator_sections(args.testbench)
    ours, _ = testbench_run(args.testbench, work, args.cases, 1)
    fine, _ = testbench_run(args.testbench, work, args.cases, 1, "dt: 0.0001, integrator: Explicit, ")
    stiffness = [r["stiffness"] for r in ours]
    print(f"{args.cases} cases of stiffness_sweep (K_E {min(stiffness):.3g} to {max(stiffness):.3g} N/m), 9 s each, one thread")
    print("accuracy, max over the cases, % of the 10 N step (force_rms, steady_state):")
    print(f"  testbench 1 ms trapezoidal vs its 0.1 ms explicit: {worst(ours, fine, 'force_rms'):.3f}, {worst(ours, fine, 'steady_state'):.3f}")
    # MuJoCo's step: the coarsest that divides the control period and stays within 1% of
    # the step of its own 0.05 ms run (beyond 2/omega_n it diverges)
    mj_fine, _ = mujoco_run(exe, work, 5e-5, stiffness, sections)
    mj_dt, mj = None, None
    for dt in (1e-3, 5e-4, 2.5e-4, 2e-4, 1.25e-4, 1e-4):
        try:
            rows, _ = mujoco_run(exe, work, dt, stiffness, sections)
            errors = (worst(rows, mj_fine, "force_rms"), worst(rows, mj_fine, "steady_state"))
        except (subprocess.CalledProcessError, ValueError):
            rows, errors = None, (math.inf, math.inf)
        ok = all(math.isfinite(e) and e <= 1.0 for e in errors)
        print(f"  MuJoCo {dt * 1e3:g} ms vs its 0.05 ms: {errors[0]:.3f}, {errors[1]:.3f}" + ("" if ok else "  (not within 1%)"))
        if ok and mj_dt is None:
            mj_dt, mj = dt, rows
    print(f"  MuJoCo {mj_dt * 1e3:g} ms vs testbench 0.1 ms explicit: {worst(mj, fine, 'force_rms'):.3f}, {worst(mj, fine, 'steady_state'):.3f}")
    testbench_run(args.testbench, work, args.cases, 1)  # leaves the scenario at the default step
    speed = {"testbench 1 ms": [], f"MuJoCo {mj_dt * 1e3:g} ms": [], "MuJoCo 0.1 ms": []}
    for _ in range(args.rounds):
        speed["testbench 1 ms"].append(testbench_speed(args.testbench, work, args.cases))
        speed[f"MuJoCo {mj_dt * 1e3:g} ms"].append(args.cases / mujoco_run(exe, work, mj_dt, stiffness, sections)[1])
        speed["MuJoCo 0.1 ms"].append(args.cases / mujoco_run(exe, work, 1e-4, stiffness, sections)[1])
    print("cases per second, one thread, simulation and controller only, in alternating rounds:")
    for name, v in speed.items():
        print(f"  {name:<16} " + "  ".join(f"{x:7.2f}" for x in v))
    ours = speed["testbench 1 ms"]
    for name, v in list(speed.items())[1:]:
        print(f"  testbench per case against {name}: " + "  ".join(f"{t / m:.2f}x" for t, m in zip(ours, v)))


if __name__ == "__main__":
    sys.exit(main())
