"""Builds force_pi.fmu, an FMI 2.0 co-simulation FMU of force_pi.c, with the system's C
compiler: modelDescription.xml (written here, its value references force_pi.c's) and
binaries/linux64/force_pi.so, zipped.

    python3 examples/fmu/build.py [OUT_DIR]      # default: examples/fmu/build
"""

import os
import subprocess
import sys
import tempfile
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))

PARAMETERS = [
    ("K", 2000.0, "the pose's translational spring, N/m"),
    ("D", 60.0, "its damper, N s/m"),
    ("KR", 50.0, "the pose's rotational spring, N m/rad"),
    ("DR", 5.0, "its damper, N m s/rad"),
    ("KI", 4.0, "integral gain of the force loop, 1/s"),
    ("DN", 60.0, "damping along the normal in contact, N s/m"),
    ("nx", 0.0, "the inward surface normal, world"),
    ("ny", 0.0, ""),
    ("nz", -1.0, ""),
]
INPUTS = (
    [(f"wrench[{i}]", "the wrench the tool applies, tool axes") for i in range(1, 7)]
    + [("depth", "the approach reference along the normal, m"), ("f_d", "desired force, N"),
       ("contact_time", "s since contact, NaN before")]
    + [(f"p[{i}]", "tool position, world") for i in range(1, 4)]
    + [(f"R[{i}]", "tool rotation, row-major, world from tool") for i in range(1, 10)]
    + [(f"v[{i}]", "tool twist, linear then angular, world") for i in range(1, 7)]
    + [(f"J[{i}]", "Jacobian, 6 rows of 3, world") for i in range(1, 19)]
    + [(f"bias[{i}]", "Coriolis, centrifugal and gravity torques") for i in range(1, 4)]
)
OUTPUTS = [(f"tau[{i}]", "joint torque, N m") for i in range(1, 4)] + [
    ("integral", "the force loop's integral, N")]


def model_description():
    rows = []
    vr = 0
    for name, start, doc in PARAMETERS:
        rows.append(f'    <ScalarVariable name="{name}" valueReference="{vr}" causality="parameter" '
                    f'variability="tunable" description="{doc}"><Real start="{start}"/></ScalarVariable>')
        vr += 1
    for name, doc in INPUTS:
        start = "0.0" if name != "contact_time" else "NaN"
        rows.append(f'    <ScalarVariable name="{name}" valueReference="{vr}" causality="input" '
                    f'description="{doc}"><Real start="{start}"/></ScalarVariable>')
        vr += 1
    first_output = vr
    for name, doc in OUTPUTS:
        rows.append(f'    <ScalarVariable name="{name}" valueReference="{vr}" causality="output" '
                    f'variability="discrete" initial="exact" description="{doc}"><Real start="0.0"/></ScalarVariable>')
        vr += 1
    rows.append(f'    <ScalarVariable name="fault" valueReference="{vr}" causality="parameter" '
                f'variability="tunable" description="0 sound; 1 aborts, 2 returns fmi2Error once the '
                f'sensed normal force exceeds fault_force"><Real start="0.0"/></ScalarVariable>')
    rows.append(f'    <ScalarVariable name="fault_force" valueReference="{vr + 1}" causality="parameter" '
                f'variability="tunable" description="N"><Real start="1e300"/></ScalarVariable>')
    rows.append(f'    <ScalarVariable name="refuse_reset" valueReference="{vr + 2}" causality="parameter" '
                f'variability="tunable" description="1: fmi2Reset returns fmi2Error">'
                f'<Real start="0.0"/></ScalarVariable>')
    outputs = "\n".join(f'      <Unknown index="{first_output + k + 1}"/>' for k in range(len(OUTPUTS)))
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="force_pi" guid="{{5b8e7d0e-force-pi-testbench}}"
  description="An integral force controller on the torque interface (force_pi.py as an FMU)"
  generationTool="examples/fmu/build.py" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="force_pi" canHandleVariableCommunicationStepSize="true"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <DefaultExperiment startTime="0.0" stepSize="0.001"/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{outputs}
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
"""


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "build")
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        so = os.path.join(tmp, "force_pi.so")
        cc = os.environ.get("CC", "cc")
        subprocess.run([cc, "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-o", so,
                        os.path.join(HERE, "force_pi.c"), "-lm"], check=True)
        fmu = os.path.join(out, "force_pi.fmu")
        partial = fmu + ".partial"
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", model_description())
            z.write(so, "binaries/linux64/force_pi.so")
            z.write(os.path.join(HERE, "force_pi.c"), "sources/force_pi.c")
        os.replace(partial, fmu)
    print(fmu)


if __name__ == "__main__":
    main()
