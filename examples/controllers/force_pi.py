"""An integral force controller on the torque interface, in Python: the tool's pose held
by a Cartesian spring and damper (Jacobian transpose), the approach followed until the
testbench declares contact, then the force along the surface normal driven to f_d by
feed-forward plus integral action; on a task with a path along the surface (protocol
version 2) the spring's target follows the path. scenarios/python_force_pi.ron runs it."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import testbench_client as tb

K, D, KR, DR = 2000.0, 60.0, 50.0, 5.0  # the pose's spring and damper
KI, DN = 4.0, 60.0                       # along the normal in contact: 1/s, N s/m


class ForcePI(tb.Controller):
    signals = ["integral"]

    def reset(self, case):
        self.n, self.dt, self.integral, self.start = case["inward"], case["period"], 0.0, None

    def update(self, obs):
        p, v, n = obs.tool_position, obs.tool_twist[:3], self.n
        self.start = self.start or (list(p), obs.tool_rotation)
        target = [s + obs.depth * ni for s, ni in zip(self.start[0], n)]
        v_d = [0.0, 0.0, 0.0]
        if obs.path_offset is not None:  # protocol 2: a path along the surface
            target = [x + o for x, o in zip(target, obs.path_offset)]
            v_d = obs.path_velocity
        f = [K * (x_d - x) - D * (vi - vdi) for x_d, x, vi, vdi in zip(target, p, v, v_d)]
        if obs.contact_time is not None:
            f_s = sum(fi * ni for fi, ni in zip(obs.force_world(), n))
            self.integral += KI * (obs.f_d - f_s) * self.dt
            push = obs.f_d + self.integral - DN * sum(vi * ni for vi, ni in zip(v, n))
            along = sum(fi * ni for fi, ni in zip(f, n))
            f = [fi + (push - along) * ni for fi, ni in zip(f, n)]  # force, not spring, on n
        e, w = obs.rotation_error(self.start[1]), obs.tool_twist[3:]
        wrench = f + [KR * ei - DR * wi for ei, wi in zip(e, w)]
        tau = [b + t for b, t in zip(obs.bias, obs.jacobian_transpose(wrench))]
        return tau, [self.integral]



if __name__ == "__main__":
    tb.run(ForcePI())
