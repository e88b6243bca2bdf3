"""A controller that holds the arm (gravity compensation and joint damping) and, in case 1
only, misbehaves in the way its argument names, 50 control periods into the case. The
other cases must run to the end in a fresh program.

With MISBEHAVE_EVERY_CASE=1 in its environment every case misbehaves, at its first
observation (before contact).

`rendezvous DIR CASES` misbehaves in no way: at its first observation each case's program
leaves a file in DIR and answers only once every one of CASES cases has, which it can only
when the testbench hands every case of a world its observation before awaiting any answer.

`fork_child DIR` forks a child that holds the program's stdout open and sleeps, leaving
its pid in DIR, and exits; `background_child DIR` forks such a child when it starts and
then serves its cases well. `duplicate_signals` names a signal twice in its hello reply.
`stderr_flood` writes 64 KiB to stderr every control period and serves its cases well.
`thread_env` serves its cases well and writes at each reset the numerical libraries'
thread counts in its environment; `parameters` writes the reset's parameters, as JSON."""

import json
import math
import os
import struct
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import testbench_client as tb

MODE = sys.argv[1]
EVERY_CASE = os.environ.get("MISBEHAVE_EVERY_CASE") == "1"
FRAMES = tb._Frames(sys.stdin.buffer, sys.stdout.buffer)  # for frames past the client


def leave_a_child():
    """Forks a child that sleeps with this program's stdout; it leaves its pid in a file."""
    pid = os.fork()
    if pid == 0:
        time.sleep(3600)
        os._exit(0)
    open(os.path.join(sys.argv[2], "child_%d" % pid), "w").close()


class Misbehave(tb.Controller):
    signals = ["i", "i"] if MODE == "duplicate_signals" else ["steps"]

    def reset(self, case):
        self.case, self.steps = case["case"], 0
        print("reset case %d" % self.case, file=sys.stderr, flush=True)
        if MODE == "parameters":
            print("parameters " + json.dumps(case["parameters"]), file=sys.stderr)
        if MODE == "thread_env":
            names = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
            print(" ".join("%s=%s" % (n, os.environ.get(n)) for n in names), file=sys.stderr)

    def update(self, obs):
        self.steps += 1
        if MODE == "rendezvous" and self.steps == 1:
            folder, cases = sys.argv[2], int(sys.argv[3])
            open(os.path.join(folder, "case_%d" % self.case), "w").close()
            deadline = time.monotonic() + 30.0
            while len(os.listdir(folder)) < cases and time.monotonic() < deadline:
                time.sleep(0.001)
        tau = [b - 2.0 * qd for b, qd in zip(obs.bias, obs.qd)]
        if MODE == "stderr_flood":
            sys.stderr.write("x" * 65535 + "\n")
        if (self.case, self.steps) == (1, 50) or (EVERY_CASE and self.steps == 1):
            if MODE == "crash":
                raise RuntimeError("the controller gave up")
            if MODE == "hang":
                time.sleep(3600)
            if MODE == "wrong_size":
                # past the client, which would refuse to pack it: one torque short
                short = tau[:-1] + [self.steps]
                FRAMES.write("C", struct.pack("<%dd" % len(short), *short))
                sys.stdin.buffer.read()
                sys.exit(0)
            if MODE == "nan":
                tau[0] = math.nan
            if MODE == "print":
                print("debugging on stdout")
                sys.stdout.flush()
            if MODE == "fork_child":
                leave_a_child()
                os._exit(0)
            if MODE == "out_of_turn":
                # a whole extra command before the one asked for
                FRAMES.write("C", struct.pack("<%dd" % (len(tau) + 1), *tau, 0.0))
            if MODE == "client_wrong_size":
                # through the client, which refuses it with the documented message
                return tau[:-1], [self.steps]
        return tau, [self.steps]


if MODE == "bad_version":
    FRAMES.read()
    FRAMES.write("h", b'{"protocol": 99}')
    sys.stdin.buffer.read()
elif MODE == "exit_at_start":
    sys.exit(3)
else:
    if MODE == "background_child":
        leave_a_child()
    tb.run(Misbehave())
