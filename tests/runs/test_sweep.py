"""rcsmflc sweep: real local pools (spawn), a real Dask LocalCluster, resume, bad specs,
a failing run recorded as an error line (issue 13)."""

from __future__ import annotations

import json
import sys

import pytest
from conftest import strip_wall_clock

from rcsmflc import cli
from rcsmflc.runs import sweep

WELDING_SPEC = """
scenarios = ["welding-step", "welding-ramp-up"]
controllers = ["rcsmflc", "pid"]
seeds = 2
seed = 7
[random]
samples = 2
"welding.noise_std" = [0.0, 0.5]
"""

# the rover-uphill profile cut to 10 m per grade; a 0.9 grade is beyond the motors
FAILING_SPEC = """
scenario = "rover-uphill"
controllers = ["pid"]
[grid]
"terrain.segments.1.length_m" = [10.0]
"terrain.segments.2.length_m" = [10.0]
"terrain.segments.1.grade" = [0.05, 0.9, -0.05]
"""


def _sweep(tmp_path, capsys, spec_text, *extra, name="s"):
    spec = tmp_path / f"{name}.toml"
    spec.write_text(spec_text)
    out = tmp_path / f"{name}.jsonl"
    status = cli.main(["sweep", str(spec), "--out", str(out), "--json", *extra])
    cap = capsys.readouterr()
    return status, cap, out


def _lines(path):
    return [json.loads(x) for x in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """The welding spec on a real 2-worker local pool."""
    tmp = tmp_path_factory.mktemp("local")
    spec = tmp / "w.toml"
    spec.write_text(WELDING_SPEC)
    out = tmp / "w.jsonl"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = cli.main(["sweep", str(spec), "--out", str(out), "--workers", "2", "--json"])
    return status, json.loads(buf.getvalue()), spec, out


def test_local_two_workers(local_run):
    status, data, spec, out = local_run
    assert status == 0
    lines = _lines(out)
    tasks = sweep.load_spec(spec).tasks
    assert len(lines) == len(tasks) == 2 * 2 * 2 * 2
    # the file is in task order, every task once, each line a whole run
    assert [ln["task"] for ln in lines] == [t.id for t in tasks]
    for ln, t in zip(lines, tasks):
        assert set(ln) == {"task", "scenario", "controller", "seed", "robot", "overrides", "result"}
        assert (ln["scenario"], ln["controller"], ln["seed"]) == (t.scenario, t.controller, t.seed)
        assert ln["result"]["controller"] == t.controller and ln["result"]["seed"] == t.seed
        assert 0.0 <= ln["overrides"]["welding.noise_std"] <= 0.5
    assert data["runs"] == 16 and data["failed"] == 0 and data["out"] == str(out)
    assert list(data["controllers"]) == ["rcsmflc", "pid"]
    for name, c in data["controllers"].items():
        assert c["runs"] == 8 and c["failed"] == 0
        conv = sum(ln["result"]["converged"] for ln in lines if ln["controller"] == name)
        assert c["converged"] == conv and c["converged_fraction"] == conv / 8
        iae = sorted(sum(p["iae"] for p in ln["result"]["phases"])
                     for ln in lines if ln["controller"] == name)
        assert c["iae_median"] == iae[3]  # nearest rank: the 4th of 8
    # each line is the run of `rcsmflc run` with the same settings
    from rcsmflc.runs import scenario as scenarios
    from rcsmflc.runs.runner import run

    t = tasks[5]
    noise = lines[5]["overrides"]["welding.noise_std"]
    direct = run(scenarios.load(t.scenario, [f"welding.noise_std={noise!r}"],
                                t.controller, t.seed)).summary
    assert strip_wall_clock({"result": direct}) == strip_wall_clock({"result": lines[5]["result"]})


def test_draws_depend_on_the_spec_seed_only(tmp_path):
    spec = tmp_path / "w.toml"
    spec.write_text(WELDING_SPEC)
    a = sweep.load_spec(spec).tasks
    assert [t.id for t in a] == [t.id for t in sweep.load_spec(spec).tasks]
    # every controller and seed meets the same draws
    draws = {t.overrides for t in a}
    assert len(draws) == 2
    spec.write_text(WELDING_SPEC.replace("seed = 7", "seed = 8"))
    assert {t.overrides for t in sweep.load_spec(spec).tasks} != draws


def test_dask_local_cluster_gives_the_same_lines(local_run, tmp_path, capsys):
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    _, _, spec, out_local = local_run
    out = tmp_path / "dask.jsonl"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        status = cli.main(["sweep", str(spec), "--out", str(out), "--address",
                           cluster.scheduler_address, "--json"])
    cap = capsys.readouterr()
    assert status == 0, cap.err
    assert json.loads(cap.out)["runs"] == 16
    assert [strip_wall_clock(x) for x in _lines(out)] == [strip_wall_clock(x) for x in _lines(out_local)]


def test_address_without_dask_is_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    status, cap, out = _sweep(tmp_path, capsys, WELDING_SPEC, "--address", "tcp://127.0.0.1:1")
    assert status == 2 and "pip install 'rcsmflc[dask]'" in cap.err
    assert not out.exists() or out.read_text() == ""


def test_resume_after_a_partial_file(local_run, tmp_path, capsys):
    _, _, spec, out_local = local_run
    full = out_local.read_text().splitlines(keepends=True)
    out = tmp_path / "r.jsonl"
    # five complete lines (out of order, as a pool writes them) and half of a sixth
    out.write_text("".join([full[7], full[0], full[3], full[12], full[9]]) + full[4][: len(full[4]) // 2])
    status = cli.main(["sweep", str(spec), "--out", str(out), "--resume", "--workers", "1", "--json"])
    cap = capsys.readouterr()
    assert status == 0, cap.err
    data = json.loads(cap.out)
    assert data["resumed"] == 5 and data["runs"] == 16
    got = out.read_text().splitlines(keepends=True)
    for i in (7, 0, 3, 12, 9):  # kept byte for byte
        assert got[i] == full[i]
    assert [strip_wall_clock(json.loads(x)) for x in got] == [strip_wall_clock(json.loads(x)) for x in full]
    # a complete file: nothing to run, the same summary
    status = cli.main(["sweep", str(spec), "--out", str(out), "--resume", "--json"])
    assert status == 0 and json.loads(capsys.readouterr().out)["resumed"] == 16


def test_existing_out_without_resume_is_refused(local_run, capsys):
    _, _, spec, out = local_run
    assert cli.main(["sweep", str(spec), "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err


def test_a_failing_run_is_an_error_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the recordings go to ./recordings/<spec>/
    status, cap, out = _sweep(tmp_path, capsys, FAILING_SPEC, "--workers", "2", "--rrd", "worst:1")
    assert status == 0, cap.err
    lines = _lines(out)
    assert len(lines) == 3
    assert "result" in lines[0] and "result" in lines[2]
    assert "result" not in lines[1] and lines[1]["error"].startswith("cannot run: ")
    assert "terrain.segments[1].grade = 0.9" in lines[1]["error"] and "\n" not in lines[1]["error"]
    data = json.loads(cap.out)
    assert data["failed"] == 1 and data["controllers"]["pid"]["failed"] == 1
    assert data["controllers"]["pid"]["converged"] == 2
    # the worst run cannot be built: not recorded; the next worst is, re-run here
    [rec] = data["recordings"]
    assert rec["task"] != lines[1]["task"] and rec["rank"] == 1
    from pathlib import Path

    assert Path(rec["path"]).stat().st_size > 0


BAD = [
    ("unknown key", 'scenario = "welding-step"\nsamples = 3\n', "unknown key 'samples'"),
    ("unknown dotted key", 'scenario = "welding-step"\n[grid]\n"welding.nope" = [1.0]\n',
     'grid."welding.nope"'),
    ("other plant's key", 'scenario = "welding-step"\n[grid]\n"noise.velocity_std" = [0.01]\n',
     'grid."noise.velocity_std"'),
    ("no such list item", 'scenario = "rover-uphill"\n[grid]\n"terrain.segments.7.grade" = [0.1]\n',
     'grid."terrain.segments.7.grade"'),
    ("out of range", 'scenario = "rover-uphill"\n[random]\nsamples = 2\n"rover.payload_kg" = [-5.0, 3.0]\n',
     'random."rover.payload_kg" = -5 '),
    ("empty grid list", 'scenario = "welding-step"\n[grid]\n"welding.noise_std" = []\n',
     'grid."welding.noise_std": the array is empty'),
    ("samples without ranges", 'scenario = "welding-step"\n[random]\nsamples = 4\n', "random.samples"),
    ("ranges without samples", 'scenario = "welding-step"\n[random]\n"welding.noise_std" = [0.0, 1.0]\n',
     "random.samples: missing"),
    ("lo > hi", 'scenario = "welding-step"\n[random]\nsamples = 2\n"welding.noise_std" = [1.0, 0.5]\n',
     'random."welding.noise_std": lo = 1 > hi = 0.5'),
    ("too many runs", 'scenario = "welding-step"\nseeds = 1000\n[random]\nsamples = 101\n'
     '"welding.noise_std" = [0.0, 1.0]\n', "more than 100,000"),
    ("unknown controller", 'scenario = "welding-step"\ncontrollers = ["pid", "nope"]\n', "controllers[1]"),
    ("unknown scenario", 'scenario = "no-such-scenario"\n', "scenario"),
    ("robots on welding", 'scenario = "welding-step"\nrobots = ["models/diffbot.urdf"]\n', "robots"),
    ("missing robot", 'scenario = "rover-uphill"\nrobots = ["models/nope.urdf"]\n', "robots[0]"),
    ("bad seeds", 'scenario = "welding-step"\nseeds = [1, 1]\n', "seeds"),
    ("not TOML", 'scenario = \n', "not valid TOML"),
]


@pytest.mark.parametrize("text,expect", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_specs_exit_2_before_any_run(tmp_path, capsys, text, expect):
    status, cap, out = _sweep(tmp_path, capsys, text)
    assert status == 2
    err = cap.err.strip()
    assert err.startswith("rcsmflc: error: ") and "\n" not in err and "Traceback" not in err
    assert expect in err, err
    assert not out.exists()
    assert cap.out == ""


def test_bad_options_exit_2(tmp_path, capsys):
    for extra, expect in ((["--rrd", "best:3"], "--rrd"), (["--workers", "0"], "--workers"),
                          (["--workers", "2", "--address", "tcp://x:1"], "--workers"),
                          (["--out", str(tmp_path / "x.csv")], "--out")):
        status, cap, _ = _sweep(tmp_path, capsys, 'scenario = "welding-step"\n', *extra)
        assert status == 2 and expect in cap.err, (extra, cap.err)
