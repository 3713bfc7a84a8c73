"""A screenshot of a recording as Rerun's viewer opens it (its default blueprint), headless.

    python tools/screenshot.py RECORDING.rrd OUT.png [--step N | --time S] [--port P]
                               [--load-wait S] [--settle S]

Starts Rerun's viewer headless (``rerun.experimental.ViewerClient``; it renders on the CPU
with Mesa's Vulkan driver: Debian's ``mesa-vulkan-drivers`` and ``libvulkan1``), opens the
file, puts the time cursor at step N of the ``step`` timeline (or at S seconds of
``sim_time``; default: the last step), paused, and saves the whole window as a PNG.  The
viewer is stopped afterwards.  Exit 0 when OUT.png was written; 2 for bad arguments;
1 when the viewer could not start or render (no Vulkan driver, say).  The PNG is written to
a temporary file beside OUT.png and renamed.
"""

from __future__ import annotations

import argparse
import ctypes.util
import os
import socket
import sys
import time
import uuid
from pathlib import Path


def vulkan_missing() -> str | None:
    """Why the headless viewer cannot render here (None: a Vulkan loader and an ICD exist)."""
    if ctypes.util.find_library("vulkan") is None:
        return "no Vulkan loader (libvulkan1)"
    dirs = ["/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d"]
    if not any(Path(d).is_dir() and any(Path(d).glob("*.json")) for d in dirs) and \
            not os.environ.get("VK_ICD_FILENAMES") and not os.environ.get("VK_DRIVER_FILES"):
        return "no Vulkan driver (mesa-vulkan-drivers)"
    return None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def last_step(path: Path) -> int:
    """The last index of the ``step`` timeline in the recording."""
    from rerun.chunk import RrdReader

    last = 0
    reader = RrdReader(path)
    for chunk in reader.stream().to_chunks():
        rb = chunk.to_record_batch()
        if "step" in rb.schema.names and rb.num_rows:
            col = rb.column("step").to_pylist()
            last = max(last, max(v for v in col if v is not None))
    return int(last)


def screenshot(rrd: Path, out: Path, step: int | None = None, time_s: float | None = None,
               port: int | None = None, load_wait_s: float = 12.0, settle_s: float = 4.0) -> None:
    from rerun.experimental import ViewerClient

    if step is None and time_s is None:
        step = last_step(rrd)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.{uuid.uuid4().hex[:12]}.tmp.png"
    viewer = ViewerClient.spawn(headless=True, port=port or free_port(), hide_welcome_screen=True)
    try:
        viewer.open(str(rrd.resolve()))
        time.sleep(load_wait_s)
        if time_s is not None:
            viewer.set_time("sim_time", duration=float(time_s), play_state="paused")
        else:
            viewer.set_time("step", sequence=int(step), play_state="paused")
        time.sleep(settle_s)
        viewer.save_screenshot(str(tmp))
        os.replace(tmp, out)
    finally:
        try:
            viewer.quit()
        finally:
            if tmp.exists():
                tmp.unlink()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording", type=Path)
    ap.add_argument("out", type=Path)
    when = ap.add_mutually_exclusive_group()
    when.add_argument("--step", type=int, help="time cursor at this step (default: the last)")
    when.add_argument("--time", dest="time_s", type=float, help="time cursor at sim_time S, s")
    ap.add_argument("--port", type=int, help="the viewer's port (default: a free one)")
    ap.add_argument("--load-wait", type=float, default=12.0, help="s to let the file load")
    ap.add_argument("--settle", type=float, default=4.0, help="s to let the view redraw")
    args = ap.parse_args(argv)
    if not args.recording.is_file() or args.recording.suffix != ".rrd":
        print(f"screenshot: error: {args.recording}: not an .rrd file", file=sys.stderr)
        return 2
    if args.out.suffix.lower() != ".png":
        print(f"screenshot: error: {args.out}: must end in .png", file=sys.stderr)
        return 2
    why = vulkan_missing()
    if why:
        print(f"screenshot: error: the headless viewer cannot render: {why}", file=sys.stderr)
        return 1
    try:
        screenshot(args.recording, args.out, args.step, args.time_s, args.port, args.load_wait,
                   args.settle)
    except Exception as exc:
        print(f"screenshot: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
