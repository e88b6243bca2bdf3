"""Replays a sequence of inputs through an FMU with fmpy, an independent FMI importer,
and checks its outputs against the testbench's.

    python3 tests/fmu/replay.py FMU INPUTS.csv OUTPUTS.csv STEP [NAME=VALUE ...]

INPUTS.csv: a header of input variable names, one row per step (the values set before
it); OUTPUTS.csv: a header of output names, one row per step (the values read after
it). Prints the largest difference; exits 1 when any output differs."""

import csv
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def rows(path):
    with open(path) as f:
        r = csv.reader(f)
        header = next(r)
        return header, [[float(v) for v in row] for row in r]


def main():
    fmu, inputs, outputs, step = sys.argv[1:5]
    step = float(step)
    parameters = dict(a.split("=") for a in sys.argv[5:])
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="replay")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr[n] for n in parameters], [float(v) for v in parameters.values()])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    in_names, u = rows(inputs)
    out_names, y = rows(outputs)
    in_refs, out_refs = [vr[n] for n in in_names], [vr[n] for n in out_names]
    worst, differing = 0.0, 0
    for k, (uk, yk) in enumerate(zip(u, y)):
        slave.setReal(in_refs, uk)
        slave.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
        got = slave.getReal(out_refs)
        for a, b in zip(got, yk):
            if a != b:
                differing += 1
                worst = max(worst, abs(a - b))
    slave.terminate()
    slave.freeInstance()
    print(f"{len(u)} steps, {len(out_names)} outputs: {differing} values differ, the largest by {worst}")
    sys.exit(1 if differing else 0)


if __name__ == "__main__":
    main()
