"""``rcsmflc plot``: real runs drawn by real matplotlib (Agg), the files read back."""

from __future__ import annotations

import json
import struct
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run
from rcsmflc.views import plot

pytest.importorskip("matplotlib")

WELD_SHORT = ["--set", "phases.0.duration_s=3"]
ROVER_SHORT = [a for i in range(3) for a in ("--set", f"terrain.segments.{i}.length_m=8")]


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    assert data[12:16] == b"IHDR"
    assert data[-8:-4] == b"IEND", "PNG not complete"
    return struct.unpack(">II", data[16:24])


def svg_size(path: Path) -> tuple[float, float]:
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg")
    w, h = root.get("width"), root.get("height")
    assert w.endswith("pt") and h.endswith("pt")
    return float(w[:-2]), float(h[:-2])


def test_welding_plot_is_a_png_of_the_stated_size(cli, tmp_path):
    out = tmp_path / "w.png"
    rc, stdout, err = cli(["plot", "welding-step", *WELD_SHORT, "--out", str(out)])
    assert rc == 0, err
    assert png_size(out) == plot.PNG_SIZE_PX == (1200, 900)
    assert str(out) in stdout
    assert [p.name for p in tmp_path.iterdir()] == ["w.png"]  # no temporary file left


def test_rover_plot_is_an_svg_of_the_stated_size(cli, tmp_path):
    out = tmp_path / "sub" / "r.svg"
    rc, _, err = cli(["plot", "rover-downhill", *ROVER_SHORT, "--controllers",
                      "rcsmflc,pid", "--out", str(out)])
    assert rc == 0, err
    assert svg_size(out) == pytest.approx(plot.SVG_SIZE_PT) == (864.0, 648.0)
    text = out.read_text()
    for label in ("speed (m/s)", "force (N)", "grade (%)", "time (s)", "rover-downhill",
                  "rover.xml", "seed 0", "m g sin"):
        assert label in text, label


def test_default_out_is_plots_scenario_controllers_png(cli, tmp_path, monkeypatch):
    """Without --out the figure is plots/<scenario>-<controllers>.png (issue 31 point 3:
    the names carry the controllers), a PNG of PNG_SIZE_PX."""
    monkeypatch.chdir(tmp_path)
    rc, _, err = cli(["plot", "welding-step", *WELD_SHORT, "--controllers", "pid"])
    assert rc == 0, err
    assert png_size(tmp_path / "plots" / "welding-step-pid.png") == plot.PNG_SIZE_PX


@pytest.mark.parametrize("args, field", [
    (["nope-scenario"], "scenario"),
    (["welding-step", "--out", "{tmp}/x.pdf"], "--out"),
    (["welding-step", "--out", "{tmp}/afile/x.png"], "--out"),
    (["welding-step", "--controllers", "pid,bogus"], "--controllers"),
    (["welding-step", "--set", "welding.nope=1"], "welding.nope"),
    ([], "plot"),
    (["--sweep", "{tmp}/missing.jsonl"], "--sweep"),
])
def test_bad_input_exits_2_and_writes_nothing(cli, tmp_path, monkeypatch, args, field):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("")
    rc, out, err = cli(["plot", *[a.replace("{tmp}", str(tmp_path)) for a in args]])
    assert rc == 2, err
    assert len(err.strip().splitlines()) == 1 and field in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_without_matplotlib_exit_2_says_how_to_install(cli, tmp_path, monkeypatch):
    for mod in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import fails
    out = tmp_path / "w.png"
    rc, _, err = cli(["plot", "welding-step", "--out", str(out)])
    assert rc == 2 and "pip install 'rcsmflc[plots]'" in err, err
    assert not out.exists()


def _sweep_lines(tmp_path: Path) -> Path:
    """A small results file in issue 13's line format: real (short) welding runs of two
    controllers over two seeds, a failed run, and an unfinished last line."""
    lines = []
    for ctl in ("rcsmflc", "pid"):
        for seed in (0, 1):
            over = {"phases.0.duration_s": 3, "welding.noise_std": 0.2}
            scn = scenarios.load("welding-step", [f"{k}={v}" for k, v in over.items()], ctl, seed)
            lines.append({"task": f"t-{ctl}-{seed}", "scenario": "welding-step",
                          "controller": ctl, "seed": seed, "robot": None, "overrides": over,
                          "result": run(scn).summary})
    lines.append({"task": "t-fail", "scenario": "welding-step", "controller": "pid", "seed": 2,
                  "robot": None, "overrides": {}, "error": "a plant fault at step 3"})
    path = tmp_path / "results.jsonl"
    path.write_text("".join(json.dumps(x) + "\n" for x in lines) + '{"task": "t-unfini')
    return path


def test_sweep_plot_reads_issue_13_lines(cli, tmp_path):
    path = _sweep_lines(tmp_path)
    rows = plot.read_sweep(str(path))
    assert len(rows) == 5  # the unfinished last line is skipped
    stats = plot.sweep_stats(rows)
    assert list(stats) == ["rcsmflc", "pid"]
    assert stats["pid"]["runs"] == 3 and stats["pid"]["failed"] == 1
    assert stats["rcsmflc"]["converged"] == sum(r["result"]["converged"] for r in rows[:2])
    out = tmp_path / "sweep.svg"
    rc, _, err = cli(["plot", "--sweep", str(path), "--out", str(out)])
    assert rc == 0, err
    assert svg_size(out) == pytest.approx(plot.SVG_SIZE_PT)
    text = out.read_text()
    assert "converged" in text and "1 failed" in text and "settling time" in text


@pytest.mark.parametrize("bad, what", [
    ("not json\n", "line 1"),
    ('{"task": 1}\n', "line 1"),
    ('[1, 2]\n', "line 1"),
])
def test_sweep_bad_file_exits_2_and_writes_nothing(cli, tmp_path, bad, what):
    path = tmp_path / "bad.jsonl"
    path.write_text(bad)
    out = tmp_path / "s.png"
    rc, _, err = cli(["plot", "--sweep", str(path), "--out", str(out)])
    assert rc == 2 and what in err and "--sweep" in err, err
    assert not out.exists()
