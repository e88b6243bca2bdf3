"""batch_lists.py's controller (plain lists, no NumPy) that exits (code 3) once case 1
has been in contact for half a second: every case in its frame must fail with the
reason, and no other."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from batch_lists import Rows, tb


class Crash(Rows):
    def update(self, cases, obs):
        for c, reference in zip(cases, obs["reference"]):
            if c == 1 and reference[4] > 0.5:  # NaN (before contact) compares false
                print("case 1 in contact for 0.5 s: exiting", file=sys.stderr)
                sys.exit(3)
        return super().update(cases, obs)


tb.run_batched(Crash(), arrays=False)
