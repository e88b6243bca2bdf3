"""examples/controllers/force_pi.py as a program written against protocol version 1: it
answers every hello with version 1, whatever the testbench speaks."""

import json
import os
import sys

here = os.path.dirname(__file__)
sys.path.insert(0, os.path.join(here, "..", "..", "python"))
sys.path.insert(0, os.path.join(here, "..", "..", "examples", "controllers"))
import testbench_client as tb
from force_pi import ForcePI


class _V1Frames(tb._Frames):
    def write(self, kind, body):
        if kind == "h":
            reply = json.loads(bytes(body))
            reply["protocol"] = 1
            body = json.dumps(reply).encode()
        super().write(kind, body)


tb._Frames = _V1Frames
tb.PROTOCOLS = (1, 2)  # reads any hello, replies 1

if __name__ == "__main__":
    tb.run(ForcePI())
