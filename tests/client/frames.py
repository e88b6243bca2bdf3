"""The Python client's frame reader on a pipe: frames that arrive joined in one read, split
across reads, and larger than its buffer, each read back whole and in order. Exits 1 with
what it read otherwise (tests/controller.rs runs it)."""

import os
import struct
import sys
import threading

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
import testbench_client as tb

SENT = [("E", b'{"case": 0}'), ("R", b"x" * 10), ("O", bytes(range(256)) * 1000),
        ("O", b"\x01" * 16), ("E", b"")]


def feed(fd):
    """Writes the frames in pieces of 7777 bytes, whatever their bounds."""
    blob = b"".join(struct.pack("<IB", len(b), ord(k)) + b for k, b in SENT)
    with os.fdopen(fd, "wb", buffering=0) as f:
        for i in range(0, len(blob), 7777):
            f.write(blob[i:i + 7777])


read_end, write_end = os.pipe()
threading.Thread(target=feed, args=(write_end,), daemon=True).start()
frames = tb._Frames(os.fdopen(read_end, "rb"), None)
got = []
while True:
    kind, body = frames.read()
    if kind is None:
        break
    got.append((kind, bytes(body)))
if got != SENT:
    sys.exit("read %r" % [(k, len(b)) for k, b in got][:10])
