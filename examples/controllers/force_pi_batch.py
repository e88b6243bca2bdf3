"""force_pi.py's integral force controller for every case of a world at once, in NumPy:
one observation frame per control period holds each case's row, one command frame
answers them all (External(batch: true, ...), docs/controller.md).

The law is force_pi.py's. Most of it is linear in the observation row x: the pose's
spring and damper, the rotation error (linear in the tool's rotation R once the start
rotation is fixed), R^T n (which turns the measured force into the sensed force along the
normal n) and the normal's damping. So each case gets a matrix G, over the columns from
tool_position to tool_twist, a column h for the approach's depth and an offset g when it
joins; y = G x + h depth + g gives all of that at once, and a period costs about a dozen
array operations whatever the number of cases (NumPy 2.2 or later, for matvec and
vecmat). examples/controllers/force_pi_batch.ron
runs it."""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import testbench_client as tb

K, D, KR, DR = 2000.0, 60.0, 50.0, 5.0  # the pose's spring and damper
KI, DN = 4.0, 60.0                       # along the normal in contact: 1/s, N s/m

# the rows of y = G x + h depth + g
FORCE, MOMENT, RT_N, NORMAL = slice(0, 3), slice(3, 6), slice(6, 9), 9


class ForcePIBatch(tb.BatchController):
    signals = ["integral"]

    def __init__(self):
        self.joining = {}   # case id -> its reset, until its first frame
        self.cases = None   # the case ids of the last frame: the rows of the arrays below

    def hello(self, info):
        self.dof, at, self.col = info["dof"], 0, {}
        for name, n in info["observation"]:  # the columns of each field in a row
            self.col[name], at = slice(at, at + n), at + n
        self.x = slice(self.col["tool_position"].start, self.col["tool_twist"].stop)

    def reset(self, case):
        self.joining[case["case"]] = case

    def update(self, cases, obs):
        if cases is not self.cases:  # the client keeps the ids' array while they stay
            self.regroup(cases, obs.rows)
        ref = obs["reference"]
        y = np.matvec(self.G, obs.rows[:, self.x]) + ref[:, 0:1] * self.h + self.g
        f_d, touching = ref[:, 3], ref[:, 4] == ref[:, 4]  # the contact clock: NaN before
        f_s = np.vecdot(y[:, RT_N], obs["wrench"][:, :3])  # n . (R f_tool)
        self.integral += touching * (self.ki_dt * (f_d - f_s))
        # in contact, the force along n is f_d + integral - DN n.v, not the spring's
        push = touching * (f_d + self.integral + y[:, NORMAL])
        wrench = y[:, :6] + push[:, None] * self.n6
        jacobian = obs["jacobian"].reshape(len(cases), 6, self.dof)
        out = self.out
        out[:, :-1] = obs["bias"] + np.vecmat(wrench, jacobian)  # + J^T wrench
        out[:, -1] = self.integral
        return out

    def regroup(self, cases, rows):
        """Rows for the frame's cases: kept for those already stepping, new for those
        joining (their start pose from this frame); cases that left are dropped."""
        kept = {c: i for i, c in enumerate(self.cases if self.cases is not None else ())}
        new = [i for i, c in enumerate(cases) if c not in kept]
        for name in ("G", "h", "g", "n6", "ki_dt", "integral"):
            old = getattr(self, name, None)
            fresh = [None] * len(cases)
            for i, c in enumerate(cases):
                if c in kept:
                    fresh[i] = old[kept[c]]
            setattr(self, name, fresh)
        for i in new:
            case = self.joining.pop(int(cases[i]))
            n = np.array(case["inward"], dtype=float)
            self.G[i], self.h[i], self.g[i] = self.linear_part(n, rows[i])
            self.n6[i] = np.concatenate([n, np.zeros(3)])
            self.ki_dt[i], self.integral[i] = KI * case["period"], 0.0
        for name in ("G", "h", "g", "n6", "ki_dt", "integral"):
            setattr(self, name, np.array(getattr(self, name)))
        self.out = np.empty((len(cases), self.dof + 1))  # the torques, then the integral
        self.cases = cases

    def linear_part(self, n, start):
        """G, h and g of one case whose inward normal is n, from its first row `start`.
        G's columns are x's: the tool's position p, rotation R (rows) and twist (v, w)."""
        col, G, h, g = self.col, np.zeros((10, 18)), np.zeros(10), np.zeros(10)
        p0, t0 = start[col["tool_position"]], start[col["tool_rotation"]].reshape(3, 3)
        p, rotation = self.in_x("tool_position"), self.in_x("tool_rotation").start
        twist = self.in_x("tool_twist")
        v, w = slice(twist.start, twist.start + 3), slice(twist.start + 3, twist.stop)
        # the spring and damper: K (p0 + depth n - p) - D v
        G[FORCE, p], G[FORCE, v], h[FORCE], g[FORCE] = -K * np.eye(3), -D * np.eye(3), K * n, K * p0
        # KR e - DR w, where force_pi.py's error e = 0.5 sum_k R[:, k] x T[:, k] (T the
        # start rotation) is linear in R: the entry R[b][c] contributes 0.5 e_b x T[:, c]
        for b in range(3):
            for c in range(3):
                G[MOMENT, rotation + 3 * b + c] = 0.5 * KR * np.cross(np.eye(3)[b], t0[:, c])
                G[RT_N.start + c, rotation + 3 * b + c] = n[b]  # (R^T n)_c = sum_b R[b][c] n_b
        G[MOMENT, w] = -DR * np.eye(3)
        # what push adds to f_d + integral: -DN n.v less the spring's force along n
        G[NORMAL, v] = -DN * n
        G[NORMAL] -= n @ G[FORCE]
        h[NORMAL], g[NORMAL] = -n @ h[FORCE], -n @ g[FORCE]
        return G, h, g

    def in_x(self, name):
        """The columns of field `name` in x."""
        span = self.col[name]
        return slice(span.start - self.x.start, span.stop - self.x.start)

if __name__ == "__main__":
    tb.run_batched(ForcePIBatch())
