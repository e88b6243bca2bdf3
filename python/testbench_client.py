"""The testbench's lock-step controller protocol, for a controller written in Python.

No dependencies beyond the standard library. Write a class with ``reset`` and
``update`` and hand an instance to :func:`run`::

    import testbench_client as tb

    class Hold(tb.Controller):
        def update(self, obs):
            return obs.bias            # gravity and Coriolis compensation only

    tb.run(Hold())

The testbench starts the program, greets it (``hello``), then for every case sends a
``reset`` and one observation per control period, each answered by a command: one value
per joint in the arm's command interface, then one per name in ``signals``. The framing is
documented byte by byte in docs/controller.md: a 4-byte little-endian length, a kind byte,
then the body (JSON for hello, reset and end; little-endian doubles for observations and
commands). Anything written to stdout other than the protocol breaks it: print to stderr.
"""

import json
import math
import struct
import sys

# the versions this client speaks: 1, and 2 for tasks with a path along the surface (the
# observation's ``path`` field); it answers the testbench's hello with the hello's own
PROTOCOLS = (1, 2)


class Observation:
    """One control instant, as the testbench sends it (see docs/controller.md).

    Attributes: ``t``; ``q``, ``qd`` (lists, chain order); ``wrench`` (force then moment
    the tool applies to the environment, tool axes, N and N m); ``depth``, ``speed``,
    ``acceleration`` (the approach reference along the inward normal, from the start
    pose); ``f_d`` (desired force, N); ``contact_time`` (None before the testbench
    declares contact); ``tool_position``; ``tool_rotation`` (3 rows, world from tool);
    ``tool_twist`` (linear then angular, world); ``jacobian`` (6 rows of ``dof``, world);
    ``bias`` (the model's Coriolis, centrifugal and gravity torques); on a task with a
    path along the surface (protocol 2), ``path_offset``, ``path_velocity`` and
    ``path_acceleration``, the path's point from where the tool touched (world; zero
    before contact and before the motion starts), else None.
    """

    def __init__(self, layout, values):
        at = 0
        fields = {}
        for name, n in layout:
            fields[name] = values[at:at + n]
            at += n
        self.t = fields["t"][0]
        self.q = fields["q"]
        self.qd = fields["qd"]
        self.wrench = fields["wrench"]
        r = fields["reference"]
        self.depth, self.speed, self.acceleration, self.f_d = r[0], r[1], r[2], r[3]
        self.contact_time = None if math.isnan(r[4]) else r[4]
        self.tool_position = fields["tool_position"]
        rot = fields["tool_rotation"]
        self.tool_rotation = [rot[0:3], rot[3:6], rot[6:9]]
        self.tool_twist = fields["tool_twist"]
        jac = fields["jacobian"]
        dof = len(self.q)
        self.jacobian = [jac[i * dof:(i + 1) * dof] for i in range(6)]
        self.bias = fields["bias"]
        path = fields.get("path")
        self.path_offset = None if path is None else path[0:3]
        self.path_velocity = None if path is None else path[3:6]
        self.path_acceleration = None if path is None else path[6:9]

    def force_world(self):
        """The force the tool applies to the environment, world axes."""
        f = self.wrench[:3]
        return [sum(self.tool_rotation[i][k] * f[k] for k in range(3)) for i in range(3)]

    def rotation_error(self, target):
        """The small rotation, world axes, that turns the tool to ``target`` (3 rows,
        world from tool): ``0.5 sum_k r_k x t_k`` over the columns."""
        r, t = self.tool_rotation, target
        return [
            0.5 * sum(r[(i + 1) % 3][k] * t[(i + 2) % 3][k] - r[(i + 2) % 3][k] * t[(i + 1) % 3][k]
                      for k in range(3))
            for i in range(3)
        ]

    def jacobian_transpose(self, wrench):
        """``J^T wrench``: the joint torques that apply ``wrench`` (force then moment,
        world axes) at the tool."""
        dof = len(self.q)
        return [sum(self.jacobian[r][j] * wrench[r] for r in range(6)) for j in range(dof)]


class Controller:
    """Override ``update``; ``reset`` and ``end`` are optional; ``signals`` names the
    extra values ``update`` returns after the command."""

    signals = []

    def hello(self, info):
        """The testbench's greeting: ``dof``, ``joints`` (name, kind, limits), ``period``,
        ``interface`` (``"effort"``, ``"position"`` or ``"velocity"``: what ``update``'s
        command is), ``servo`` (the robot's servo for the last two), ``urdf``,
        ``end_effector``."""

    def reset(self, case):
        """A case starts: ``case``, ``q0``, ``period``, ``inward``, ``surface_point``,
        ``nominal`` (stiffness, damping, mass), ``approach``, ``contact_threshold``,
        ``link_masses``, ``parameters`` (the scenario's parameters for the controller
        in this case, by name: fixed or drawn for the case)."""

    def update(self, obs):
        """The command for ``obs``: a list of one value per joint, or a pair (command,
        signals)."""
        raise NotImplementedError

    def end(self, report):
        """A case ended: ``case``, ``passed``, ``failures``, ``metrics``."""


_AT = 3  # where a frame is read to in the buffer, so that its body is 8-byte aligned


class _Frames:
    """The protocol's frames on two binary streams, read straight from the pipe into one
    buffer kept from frame to frame: a frame's body is a memoryview of it, always at the
    same place, valid until the next read."""

    def __init__(self, stdin, stdout):
        self.stream = stdin  # kept: closing it would close its raw file
        self.stdin = getattr(stdin, "raw", stdin)  # one system call per read, no copy
        self.stdout = stdout
        self.buffer = bytearray(1 << 16)
        self.end = _AT      # what has been read ends here; the next frame starts at _AT
        self.taken = None   # where the last frame read ended

    def _fill(self, need):
        if need > len(self.buffer):
            bigger = bytearray(need)  # a new buffer: views of the old one stay valid
            bigger[:self.end] = self.buffer[:self.end]
            self.buffer = bigger
        while self.end < need:
            n = self.stdin.readinto(memoryview(self.buffer)[self.end:])
            if not n:
                return False
            self.end += n
        return True

    def read(self):
        """The next frame's kind and body (a memoryview), or (None, None) at the end."""
        if self.taken is not None:  # what followed the last frame moves to _AT
            rest = self.end - self.taken
            self.buffer[_AT:_AT + rest] = self.buffer[self.taken:self.end]
            self.end, self.taken = _AT + rest, None
        if not self._fill(_AT + 5):
            return None, None
        n, kind = struct.unpack_from("<IB", self.buffer, _AT)
        if not self._fill(_AT + 5 + n):
            return None, None
        self.taken = _AT + 5 + n
        return chr(kind), memoryview(self.buffer)[_AT + 5:self.taken]

    def write(self, kind, body):
        """Writes a frame whose body is bytes or any contiguous buffer (a NumPy array)."""
        self.stdout.write(struct.pack("<IB", memoryview(body).nbytes, ord(kind)))
        self.stdout.write(body)
        self.stdout.flush()


def _serve(controller, stdin, stdout, batch, answerer):
    """The conversation: the hello, then resets, observations and ends until the input
    ends. ``answerer(info, signals)`` gives the function from an observation frame's body
    to the command frame's."""
    frames = _Frames(stdin or sys.stdin.buffer, stdout or sys.stdout.buffer)
    kind, body = frames.read()
    if kind != "H":
        raise SystemExit("testbench_client: expected the testbench's hello")
    info = json.loads(bytes(body))
    if info["protocol"] not in PROTOCOLS:
        raise SystemExit("testbench_client: the testbench speaks protocol %s" % info["protocol"])
    if bool(info.get("batch")) != batch:
        raise SystemExit("testbench_client: External(batch: true, ...) is served by "
                         "run_batched, an External without it by run")
    signals = list(controller.signals)
    answer = answerer(info, signals)
    controller.hello(info)
    frames.write("h", json.dumps({"protocol": info["protocol"], "signals": signals}).encode())
    while True:
        kind, body = frames.read()
        if kind is None:
            return
        if kind == "O":
            frames.write("C", answer(body))
        elif kind == "R":
            controller.reset(json.loads(bytes(body)))
            frames.write("r", b"")
        elif kind == "E":
            controller.end(json.loads(bytes(body)))
        else:
            raise SystemExit("testbench_client: unexpected frame kind %r" % kind)


def run(controller, stdin=None, stdout=None):
    """Serves ``controller`` until the testbench closes the input."""
    def answerer(info, signals):
        layout = [(name, n) for name, n in info["observation"]]
        unpack = struct.Struct("<%dd" % sum(n for _, n in layout)).unpack
        width = info["dof"] + len(signals)
        pack = struct.Struct("<%dd" % width).pack

        def answer(body):
            result = controller.update(Observation(layout, unpack(body)))
            command, extra = result if isinstance(result, tuple) else (result, [])
            values = [*command, *extra]
            if len(values) != width:
                raise SystemExit(
                    "testbench_client: command of the wrong size: %d values, expected %d"
                    " (joints, then signals)" % (len(values), width))
            return pack(*values)
        return answer
    _serve(controller, stdin, stdout, False, answerer)

class BatchController:
    """Every case of a world at once, for ``External(batch: true, ...)``: override
    ``update(cases, obs)``. ``cases`` holds the ids of the cases in this period's frame
    (the ids their ``reset`` named), the same object from frame to frame while they stay
    the same. ``obs``, a :class:`Frame`, maps each observation field (``t``, ``q``,
    ``wrench``, ``reference``, ``tool_rotation``, ``jacobian``, ...) to its values, one
    row per case, and ``obs.rows`` holds the whole observations: NumPy arrays of shape
    (cases, values) when NumPy is installed, lists of rows otherwise. The arrays are views
    of the frame as it was read, which the next frame overwrites: copy what you keep
    beyond the call. Return the commands, one row per case: one value per joint, then one
    per name in ``signals`` (an array you reuse from call to call is sent as it is).
    ``reset`` and ``end`` come one case at a time."""

    signals = []

    def hello(self, info):
        """As :meth:`Controller.hello`; ``info["batch"]`` is true."""

    def reset(self, case):
        """A case joins the batch: the fields of :meth:`Controller.reset`."""

    def update(self, cases, obs):
        """The commands for ``cases``, one row each, in their order."""
        raise NotImplementedError

    def end(self, report):
        """A case ended (it left the batch when it stopped stepping)."""


class Frame(dict):
    """A batched observation frame: each field's rows by name, and ``rows``, the whole
    observations one row per case (``info["observation"]`` gives the columns)."""

    def __init__(self, fields, rows):
        super().__init__(fields)
        self.rows = rows


class _FrameViews:
    """NumPy views of an observation frame in the reading buffer, made again only when the
    buffer or the number of cases changes: decoding a frame then costs no array
    operation (the case ids are converted when they change)."""

    def __init__(self, np, spans, width):
        self.np, self.spans, self.width = np, spans, width
        self.buffer, self.k, self.id_bytes = None, -1, None

    def decode(self, body):
        k = int(struct.unpack_from("<d", body)[0])
        if body.obj is not self.buffer or k != self.k:  # bodies start at one place
            v = self.np.frombuffer(body, dtype="<f8", count=1 + k + k * self.width)
            obs = v[1 + k:].reshape(k, self.width)
            self.buffer, self.k, self.id_bytes, self.raw_ids = body.obj, k, None, v[1:1 + k]
            self.fields = Frame({name: obs[:, a:b] for name, a, b in self.spans}, obs)
        ids = bytes(body[8:8 + 8 * k])
        if ids != self.id_bytes:
            self.id_bytes, self.ids = ids, self.raw_ids.astype(int)
        return self.ids, self.fields


def _batch_codec(layout, row, arrays):
    """How a batched frame's doubles become (ids, fields) and commands become bytes:
    with NumPy when ``arrays`` (None: when NumPy is there)."""
    np = None
    if arrays is not False:
        try:
            import numpy as np
        except ImportError:
            if arrays:
                raise
    spans, at = [], 0
    for name, n in layout:
        spans.append((name, at, at + n))
        at += n
    width = at
    if np is not None:
        views = _FrameViews(np, spans, width)

        def encode(commands, k):
            c = np.ascontiguousarray(commands, dtype="<f8")
            if c.shape != (k, row):
                raise SystemExit(
                    "testbench_client: commands of the wrong size: shape %s, expected (%d, %d)"
                    " (a row per case: joints, then signals)" % (c.shape, k, row))
            return c
        return views.decode, encode
    else:
        last = {"raw": None, "ids": None}

        def decode(body):
            v = struct.unpack("<%dd" % (len(body) // 8), body)
            k = int(v[0])
            rows = [v[1 + k + i * width:1 + k + (i + 1) * width] for i in range(k)]
            if v[1:1 + k] != last["raw"]:
                last["raw"], last["ids"] = v[1:1 + k], [int(c) for c in v[1:1 + k]]
            return last["ids"], Frame(
                {name: [list(r[a:b]) for r in rows] for name, a, b in spans}, rows)

        def encode(commands, k):
            sizes = [len(r) for r in commands]
            if len(sizes) != k or any(n != row for n in sizes):
                raise SystemExit(
                    "testbench_client: commands of the wrong size: %d rows of %s values,"
                    " expected %d rows of %d (a row per case: joints, then signals)"
                    % (len(sizes), sizes, k, row))
            flat = [float(x) for r in commands for x in r]
            return struct.pack("<%dd" % len(flat), *flat)
    return decode, encode


def run_batched(controller, stdin=None, stdout=None, arrays=None):
    """Serves ``controller``, a :class:`BatchController`, until the testbench closes the
    input; its observations as NumPy arrays when ``arrays`` (None: when NumPy is
    installed), as lists of rows when it is False."""
    def answerer(info, signals):
        decode, encode = _batch_codec(info["observation"], info["dof"] + len(signals), arrays)

        def answer(body):
            cases, obs = decode(body)
            return encode(controller.update(cases, obs), len(cases))
        return answer
    _serve(controller, stdin, stdout, True, answerer)
