"""Screenshots of recordings in a headless rerun viewer, for the README.

    python scripts/screenshot.py FILE.rrd OUT.png [--size 1600x1000] [--impact RECORDING_ID CASE T0 T1]
    python scripts/screenshot.py --live SECONDS OUT.png -- testbench run SCENARIO --connect

Needs rerun-sdk==0.36.3 and a Vulkan driver (Debian: mesa-vulkan-drivers). The viewer
opens FILE.rrd with the blueprint that came with it; with --impact it instead shows case
CASE's 3D scene close up beside its forces, the time cursor looping over [T0, T1] s (the
recording's own view starts at the end of the run, when friction has relaxed). With
--live it runs the command given after `--` with the viewer's URL appended to its
`--connect`, and takes the screenshot SECONDS into the run.
"""

import argparse
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb
from rerun.experimental import ViewerClient

PORT = 9911


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--live", type=float, metavar="SECONDS")
    ap.add_argument("paths", nargs="+", metavar="FILE.rrd OUT.png")
    ap.add_argument("--size", default="1600x1000")
    ap.add_argument("--impact", nargs=4, metavar=("RECORDING_ID", "CASE", "T0", "T1"))
    args = sys.argv[1:]
    command = args[args.index("--") + 1 :] if "--" in args else []
    a = ap.parse_args(args[: len(args) - len(command) - (1 if command else 0)])
    a.rrd, a.out = (None, a.paths[0]) if a.live is not None else a.paths
    viewer_cmd = Path(sys.executable).with_name("rerun")
    files = [a.rrd] if a.rrd else []
    viewer = subprocess.Popen(
        [viewer_cmd, "--headless", "--port", str(PORT), "--window-size", a.size, "--hide-welcome-screen", *files],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # the rerun command is a script that starts the viewer
    )
    url = f"rerun+http://127.0.0.1:{PORT}/proxy"
    try:
        deadline = time.monotonic() + 120
        while True:  # until the viewer answers on its port
            try:
                socket.create_connection(("127.0.0.1", PORT), timeout=1).close()
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        time.sleep(5)  # the viewer loads the file after it opens its port
        run = None
        if a.live is not None:
            run = subprocess.Popen([*command, url])
            time.sleep(a.live)
        if a.impact:
            rec_id, case, t0, t1 = a.impact
            app = "testbench_" + rec_id.split("-")[0]
            rec = rr.RecordingStream(app, recording_id=rec_id)
            rec.connect_grpc(url)
            base = f"/cases/{int(case):04}"
            ns = lambda t: int(float(t) * 1e9)  # noqa: E731
            rec.send_blueprint(
                rrb.Blueprint(
                    rrb.Horizontal(
                        rrb.Spatial3DView(
                            origin=f"{base}/world",
                            name=f"case {int(case):04} at impact",
                            eye_controls=rrb.EyeControls3D(
                                position=[0.75, -0.25, 0.45], look_target=[0.63, 0.0, 0.33], eye_up=[0, 0, 1]
                            ),
                        ),
                        rrb.TimeSeriesView(origin=f"{base}/force", name="force (N)"),
                        column_shares=[1.2, 1.0],
                    ),
                    rrb.TimePanel(
                        timeline="sim_time",
                        play_state="playing",
                        loop_mode="selection",
                        time_selection=rr.datatypes.AbsoluteTimeRange(min=ns(t0), max=ns(t1)),
                    ),
                    collapse_panels=True,
                ),
                make_active=True,
            )
            time.sleep(4)
        ViewerClient.connect(url).save_screenshot(str(Path(a.out).resolve()))
        time.sleep(2)
        if run is not None:
            run.wait()
    finally:
        os.killpg(viewer.pid, signal.SIGTERM)


if __name__ == "__main__":
    main()
