"""force_pi.py's integral force controller for every case of a world at once, in NumPy:
one observation frame per control period holds each case's row, one command frame
answers them all (External(batch: true, ...), docs/controller.md). The law is
force_pi.py's on arrays, one row per case. examples/controllers/force_pi_batch.ron runs it."""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import testbench_client as tb

K, D, KR, DR = 2000.0, 60.0, 50.0, 5.0  # the pose's spring and damper
KI, DN = 4.0, 60.0                       # along the normal in contact: 1/s, N s/m
UPPER, LOWER = np.array([7, 2, 3]), np.array([5, 6, 1])  # A21, A02, A10 and A12, A20, A01


class ForcePIBatch(tb.BatchController):
    signals = ["integral"]

    def __init__(self):
        self.joining = {}   # case id -> (inward normal, period), until its first frame
        self.order = ()     # the case ids of the last frame, the rows of the arrays below
        self.joints = 0
        self.n = self.ki_dt = self.integral = self.p0 = self.r0 = None

    def hello(self, info):
        self.joints = info["dof"]

    def reset(self, case):
        self.joining[case["case"]] = (case["inward"], case["period"])

    def update(self, cases, obs):
        p, twist, r = obs["tool_position"], obs["tool_twist"], obs["tool_rotation"]
        order = tuple(cases.tolist())
        if order != self.order:
            self.regroup(order, p, r.reshape(-1, 3, 3))
        n, v, ref = self.n, twist[:, :3], obs["reference"]
        r = r.reshape(-1, 3, 3)
        f_d, touching = ref[:, 3], ref[:, 4] == ref[:, 4]  # the contact clock: NaN before
        f = self.k_p0 + ref[:, 0:1] * self.k_n - K * p - D * v
        # the sensed force along n: n . (R f_tool), with n^T R as one row per case
        f_s = (n[:, None, :] @ r @ obs["wrench"][:, :3, None])[:, 0, 0]
        self.integral += touching * (self.ki_dt * (f_d - f_s))
        push = f_d + self.integral - DN * (v * n).sum(axis=1)
        f += (touching * (push - (f * n).sum(axis=1)))[:, None] * n  # force, not spring, on n
        # the rotation error 0.5 sum_k r_k x t_k over the columns (force_pi.py's), which
        # is the vector of the skew part of A = T R^T: 0.5 (A21 - A12, A02 - A20, A10 - A01)
        a = (self.r0 @ r.transpose(0, 2, 1)).reshape(-1, 9)
        wrench = self.wrench
        wrench[:, :3] = f
        wrench[:, 3:] = (0.5 * KR) * (np.take(a, UPPER, axis=1) - np.take(a, LOWER, axis=1))
        wrench[:, 3:] -= DR * twist[:, 3:]
        out = self.out
        out[:, :-1] = obs["bias"] + (wrench[:, None, :] @ obs["jacobian"].reshape(len(order), 6, -1))[:, 0, :]
        out[:, -1] = self.integral
        return out

    def regroup(self, order, p, r):
        """Rows for the frame's cases: kept for those already stepping, new for those
        joining (their start pose from this frame); cases that left are dropped."""
        rows = {c: i for i, c in enumerate(self.order)}
        def column(old, new):
            return np.array([old[rows[c]] if c in rows else new(i, c) for i, c in enumerate(order)])
        self.n = column(self.n, lambda i, c: self.joining[c][0])
        self.ki_dt = column(self.ki_dt, lambda i, c: KI * self.joining[c][1])
        self.integral = column(self.integral, lambda i, c: 0.0)
        self.p0 = column(self.p0, lambda i, c: p[i])
        self.r0 = column(self.r0, lambda i, c: r[i])
        self.k_p0, self.k_n = K * self.p0, K * self.n
        self.wrench = np.empty((len(order), 6))
        self.out = np.empty((len(order), self.joints + 1))  # the torques, then the integral
        for c in order:
            self.joining.pop(c, None)
        self.order = order



if __name__ == "__main__":
    tb.run_batched(ForcePIBatch())
