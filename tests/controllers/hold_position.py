"""A controller on the position interface: it holds the start configuration, commanding
q0 as every joint's position target, after checking that the hello names the position
interface and its servo (it exits with an error otherwise, which fails the case)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import testbench_client as tb


class HoldPosition(tb.Controller):
    signals = ["target_0"]

    def hello(self, info):
        if info["interface"] != "position" or info["servo"]["bandwidth"] != 10.0:
            raise SystemExit("expected the position interface at 10 Hz: %r" % info)

    def reset(self, case):
        self.q0 = case["q0"]

    def update(self, obs):
        return list(self.q0), [self.q0[0]]


tb.run(HoldPosition())
