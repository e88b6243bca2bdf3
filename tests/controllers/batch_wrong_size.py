"""batch_lists.py's controller (plain lists, no NumPy) that drops the last value of case
1's row once case 1 has been in contact for half a second: the client must refuse the
commands with the documented message, and every case in the frame fail with it."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from batch_lists import Rows, tb


class Short(Rows):
    def update(self, cases, obs):
        out = super().update(cases, obs)
        for i, (c, reference) in enumerate(zip(cases, obs["reference"])):
            if c == 1 and reference[4] > 0.5:  # NaN (before contact) compares false
                out[i] = out[i][:-1]
        return out


tb.run_batched(Short(), arrays=False)
