"""tools/screenshot.py: a real headless viewer renders a real recording (needs Vulkan)."""

from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import screenshot  # noqa: E402

WHY = screenshot.vulkan_missing()


@pytest.mark.skipif(WHY is not None, reason=f"the headless Rerun viewer needs Vulkan here: {WHY}")
def test_screenshot_of_a_rover_recording(tmp_path):
    rrd, png = tmp_path / "r.rrd", tmp_path / "shot.png"
    short = [a for i in range(3) for a in ("--set", f"terrain.segments.{i}.length_m=8")]
    subprocess.run([sys.executable, "-m", "rcsmflc.cli", "run", "rover-downhill", *short,
                    "--rrd", str(rrd), "--quiet"], check=True, cwd=REPO, capture_output=True)
    r = subprocess.run([sys.executable, str(REPO / "tools" / "screenshot.py"), str(rrd), str(png),
                        "--step", "1500", "--load-wait", "6", "--settle", "3"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    assert w >= 800 and h >= 600
    assert len(data) > 50_000  # a rendered window, not a blank one
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_screenshot_refuses_a_bad_recording(tmp_path):
    r = subprocess.run([sys.executable, str(REPO / "tools" / "screenshot.py"),
                        str(tmp_path / "none.rrd"), str(tmp_path / "x.png")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "not an .rrd" in r.stderr
    assert not (tmp_path / "x.png").exists()
