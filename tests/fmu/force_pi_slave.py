"""examples/fmu/force_pi.c's law as a PythonFMU slave: the same variables by name, the same
arithmetic in the same order, exported by another tool (PythonFMU's own binary and
modelDescription.xml). tests/fmu.rs builds it with `python -m pythonfmu build` and runs
python_force_pi's cases on both FMUs."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

PARAMETERS = {"K": 2000.0, "D": 60.0, "KR": 50.0, "DR": 5.0, "KI": 4.0, "DN": 60.0,
              "nx": 0.0, "ny": 0.0, "nz": -1.0}
ARRAYS = {"wrench": 6, "p": 3, "R": 9, "v": 6, "J": 18, "bias": 3}


class ForcePI(Fmi2Slave):
    author = "testbench"
    description = "force_pi.c's integral force law, exported by PythonFMU"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name, value in PARAMETERS.items():
            setattr(self, name, value)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        # 0 rather than NaN to start: PythonFMU writes start="nan", which the schema's
        # xs:double (NaN) refuses; the importer sets every input before each step
        self.depth, self.f_d, self.contact_time = 0.0, 0.0, 0.0
        for name in ("depth", "f_d", "contact_time"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name, n in ARRAYS.items():
            setattr(self, name, [0.0] * n)
            for i in range(n):
                self.register_variable(Real(
                    "%s[%d]" % (name, i + 1), causality=Fmi2Causality.input,
                    getter=lambda a=name, i=i: getattr(self, a)[i],
                    setter=lambda x, a=name, i=i: getattr(self, a).__setitem__(i, x)))
        self.tau, self.integral, self.start = [0.0] * 3, 0.0, None
        for i in range(3):
            self.register_variable(Real("tau[%d]" % (i + 1), causality=Fmi2Causality.output,
                                        getter=lambda i=i: self.tau[i]))
        self.register_variable(Real("integral", causality=Fmi2Causality.output))

    def do_step(self, t, h):
        p, R, tw, J, w = self.p, self.R, self.v, self.J, self.wrench
        n = (self.nx, self.ny, self.nz)
        if self.start is None:
            self.start = (list(p), list(R))
        p0, r0 = self.start
        f = [self.K * (p0[i] + self.depth * n[i] - p[i]) - self.D * tw[i] for i in range(3)]
        if self.contact_time == self.contact_time:  # not NaN: in contact
            fw = [R[3 * i] * w[0] + R[3 * i + 1] * w[1] + R[3 * i + 2] * w[2]
                  for i in range(3)]
            f_s = vn = along = 0.0
            for i in range(3):
                f_s += fw[i] * n[i]
            self.integral += self.KI * (self.f_d - f_s) * h
            for i in range(3):
                vn += tw[i] * n[i]
            push = self.f_d + self.integral - self.DN * vn
            for i in range(3):
                along += f[i] * n[i]
            f = [f[i] + (push - along) * n[i] for i in range(3)]
        e = []
        for i in range(3):
            a, b = (i + 1) % 3, (i + 2) % 3
            s = 0.0
            for k in range(3):
                s += R[3 * a + k] * r0[3 * b + k] - R[3 * b + k] * r0[3 * a + k]
            e.append(0.5 * s)
        wrench = f + [self.KR * e[i] - self.DR * tw[3 + i] for i in range(3)]
        for j in range(3):
            tau = 0.0
            for r in range(6):
                tau += J[3 * r + j] * wrench[r]
            self.tau[j] = self.bias[j] + tau
        return True
