"""A batched program on plain lists (no NumPy): force_pi.py's ForcePI, one instance per
case, stepped row by row. Its metrics must be the per-case program's exactly."""

import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "python"))
sys.path.insert(0, os.path.join(here, "..", "..", "examples", "controllers"))
import testbench_client as tb
from force_pi import ForcePI


class Rows(tb.BatchController):
    signals = ForcePI.signals

    def hello(self, info):
        self.layout = info["observation"]
        self.cases = {}

    def reset(self, case):
        self.cases[case["case"]] = ForcePI()
        self.cases[case["case"]].reset(case)

    def update(self, cases, obs):
        out = []
        for i, c in enumerate(cases):
            row = [v for name, _ in self.layout for v in obs[name][i]]
            tau, signals = self.cases[c].update(tb.Observation(self.layout, row))
            out.append(list(tau) + list(signals))
        return out


if __name__ == "__main__":
    tb.run_batched(Rows(), arrays=False)
