"""Rerun recordings: what the file holds, read back with the rerun-sdk's own reader.

Every recording here is real: written by ``rcsmflc run`` / ``rcsmflc compare`` (in-process
or in a subprocess) or by :func:`rcsmflc.views.recording.write`, read back with
``rerun.chunk.RrdReader`` and checked with the ``rerun rrd verify`` of the installed SDK.
No part of Rerun is mocked.  The runs are short (a few metres of each grade, a 3 s weld)
so the whole file takes seconds.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request
import warnings
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pytest
from conftest import read_rrd, texts
from rerun.chunk import RrdReader

from rcsmflc.cli import Progress, applicable_controllers, main
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run
from rcsmflc.views import recording, recording_scene, rerun_columns

REPO = Path(__file__).resolve().parents[2]
RERUN = Path(sys.executable).parent / "rerun"
#: a short rover-uphill: 8 m of each grade (still three phases and RC-SMFLC crossings)
ROVER_SHORT = ["terrain.segments.0.length_m=8", "terrain.segments.1.length_m=8",
               "terrain.segments.2.length_m=8"]
WELD_SHORT = ["phases.0.duration_s=3"]
#: a rover run that faults: over a sharp 60 % drop at 15 m/s the rover flips (~2300 steps);
#: a physics step far too long (rover.timestep_s=0.2) did this before timesteps were bounded
FLIP = ["--set", "terrain.transition_m=0", "--set", "terrain.segments.1.grade=-0.6",
        "--set", "speed.target_mps=15", "--set", "speed.ramp_s=1"]
#: every .rrd a test wrote, for the ``rerun rrd verify`` test at the end
WRITTEN: list[Path] = []


def sets(overrides: list[str]) -> list[str]:
    return [a for s in overrides for a in ("--set", s)]


def cli_json(capsys, argv: list[str]) -> dict:
    capsys.readouterr()
    rc = main(argv + ["--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


# -- reading a recording back ---------------------------------------------------------------------
def series(batches: list[pa.RecordBatch]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(step, sim_time_s, value)`` of a scalar entity, sorted by step (temporal rows only)."""
    steps, times, values = [], [], []
    for rb in batches:
        if "step" not in rb.schema.names or "Scalars:scalars" not in rb.schema.names:
            continue
        steps.append(rb.column("step").to_numpy())
        times.append(rb.column("sim_time").cast(pa.int64()).to_numpy() * 1e-9)
        col = rb.column("Scalars:scalars")
        assert pc.all(pc.equal(pc.list_value_length(col), 1)).as_py(), "one scalar per row"
        values.append(pc.list_flatten(col).to_numpy(zero_copy_only=False))
    s, t, v = (np.concatenate(x) for x in (steps, times, values))
    order = np.argsort(s, kind="stable")
    return s[order], t[order], v[order]


def at_every_step(batches, n: int) -> np.ndarray:
    """A series' value at every step 0..n-1 by latest-at (the last row at or before it)."""
    s, _, v = series(batches)
    idx = np.searchsorted(s, np.arange(n), side="right") - 1
    assert idx.min() >= 0, "the series must start at step 0"
    return v[idx]


def free_ports(n: int) -> list[int]:
    """``n`` distinct ports free now (all held open until all are chosen: two sockets
    closed in turn may be given the same port)."""
    socks = [socket.socket() for _ in range(n)]
    try:
        for s in socks:
            s.bind(("0.0.0.0", 0))  # as Rerun's servers bind
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def free_port() -> int:
    return free_ports(1)[0]


def wait_listening(port: int, timeout_s: float = 20.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.05)
    raise AssertionError(f"nothing listens on port {port} after {timeout_s} s")


# -- recordings shared by several tests (written once per module) ----------------------------------
@pytest.fixture(scope="module")
def rover_run(tmp_path_factory):
    """The same short rover run through the runner and :func:`recording.write`:
    (RunResult, entities) so the file can be compared with what the run computed."""
    scn = scenarios.load("rover-uphill", ROVER_SHORT)
    result = run(scn, bodies=True)
    path = tmp_path_factory.mktemp("rover-run") / "rover-run.rrd"
    recording.write([result], path)
    WRITTEN.append(path)
    return result, read_rrd(path)


@pytest.fixture(scope="module")
def weld_run(tmp_path_factory):
    """A 3 s welding-step run through the runner and :func:`recording.write`."""
    scn = scenarios.load("welding-step", WELD_SHORT)
    result = run(scn)
    path = tmp_path_factory.mktemp("weld") / "weld.rrd"
    recording.write([result], path)
    WRITTEN.append(path)
    return result, read_rrd(path)


# -- what a run's recording holds -----------------------------------------------------------------
def test_rover_recording_holds_every_documented_entity(rover_run):
    """A rover run's file holds every entity path the module documents (RC-SMFLC included)."""
    result, ents = rover_run
    assert result.summary["phases"][0]["crossings"] > 0  # so the crossing entities exist
    missing = [p for p in recording.entity_paths("rover", rc=True) if p not in ents]
    assert not missing, missing


def test_welding_recording_holds_every_documented_entity_and_no_3d(weld_run):
    """A welding run's file holds every documented welding entity and nothing under world/."""
    _, ents = weld_run
    missing = [p for p in recording.entity_paths("welding", rc=True) if p not in ents]
    assert not missing, missing
    assert not [e for e in ents if e.startswith("world")]


def test_docs_name_every_entity_path():
    """docs/recordings.md names every entity path the module logs."""
    section = (REPO / "docs" / "recordings.md").read_text(encoding="utf-8")
    paths = set(recording.entity_paths("rover") + recording.entity_paths("welding"))
    # the page writes the unit-suffixed RC paths once, as ``..._<u>`` (input units) or
    # ``..._<y>`` (output units)
    generic = {re.sub(r"_(mps|k_per_s)$", "_<y>", re.sub(r"_(n|kw)$", "_<u>", p))
               if p.startswith("rc/") else p for p in paths}
    missing = sorted(p for p in generic if p not in section)
    assert not missing, missing


def test_speed_has_one_sample_per_step_and_the_json_final_error_follows_from_the_file(
        capsys, tmp_path):
    """The CLI's recording has one speed sample per step (JSON ``steps``), and every
    phase's ``final_abs_error`` recomputed from the file's true and desired speed equals
    the JSON's (mean |e| over the phase's last second)."""
    rover = tmp_path / "rover.rrd"
    summary = cli_json(capsys, ["run", "rover-uphill", *sets(ROVER_SHORT), "--rrd",
                                str(rover)])
    WRITTEN.append(rover)
    ents = read_rrd(rover)
    n = summary["steps"]
    for path in ("speed/v_mps", "speed/v_true_mps", "error/e_mps"):
        s, _, _ = series(ents[path])
        assert np.array_equal(s, np.arange(n)), path
    _, t, v_true = series(ents["speed/v_true_mps"])
    v_d = at_every_step(ents["speed/v_d_mps"], n)
    dt = t[1] - t[0]
    w = int(round(1.0 / dt))
    for ph in summary["phases"]:
        a = int(np.searchsorted(t, ph["start_s"] - 0.5 * dt))
        b = int(np.searchsorted(t, ph["end_s"] - 0.5 * dt))
        e = np.abs(v_true[a:b] - v_d[a:b])[-w:]
        assert np.mean(e) == pytest.approx(ph["final_abs_error"], rel=1e-9, abs=1e-12), ph
    assert summary["recording"] == str(rover)


def test_every_series_equals_the_run_at_every_step(rover_run):
    """Each plotted series of the rover file, read at every step (latest-at), equals the
    array the run computed, including those logged only where their value changes."""
    result, ents = rover_run
    tr = result.trace
    n = len(tr.t_s)
    g = -result.model.opt.gravity[2]
    expected = {
        "speed/v_mps": tr.y, "speed/v_true_mps": tr.y_true, "speed/v_d_mps": tr.y_d,
        "error/e_mps": tr.y_true - tr.y_d, "force/total_n": tr.u,
        "force/feedforward_n": tr.extra["f_ff_n"], "force/pd_n": tr.extra["f_pd_n"],
        "force/adaptive_n": tr.extra["f_rc_n"], "wheels/torque_nm": tr.extra["torque_nm"],
        "wheels/saturated": tr.extra["saturated"].astype(float), "grade/truth": tr.extra["grade"],
        "grade/implied": tr.extra["f_rc_n"] / (result.summary["mass_kg"] * g),
        "rc/bracket/universe_lo_n": tr.universe_lo, "rc/bracket/universe_hi_n": tr.universe_hi,
        "rc/delta_n": tr.delta, "rc/state/mode": tr.mode, "rc/state/events": tr.events,
        "rc/state/crossings": tr.crossings,
    }
    for path, want in expected.items():
        got = at_every_step(ents[path], n)
        np.testing.assert_array_equal(got, np.asarray(want, dtype=float), err_msg=path)
    # the RC-SMFLC state changes only at its events: far fewer rows than steps
    assert len(series(ents["rc/state/mode"])[0]) < n / 10


def test_hand_built_columns_are_what_rerun_own_builders_send():
    """The scalar, translation and quaternion columns the recording builds straight from
    arrays (and the index columns of :class:`rerun_columns.Timelines`) are the arrow arrays,
    descriptors and timelines that ``rr.Scalars.columns``, ``rr.Transform3D.columns`` and
    ``rr.TimeColumn`` produce for the same data."""
    import rerun as rr

    rng = np.random.default_rng(0)
    values, pos, quat = rng.normal(size=7), rng.normal(size=(7, 3)), rng.normal(size=(7, 4))
    ours = [rerun_columns.scalar_column(values),
            rerun_columns.vector_column(rerun_columns.TRANSLATION, pos),
            rerun_columns.vector_column(rerun_columns.QUATERNION, quat)]
    theirs = [*rr.Scalars.columns(scalars=values),
              *rr.Transform3D.columns(translation=pos, quaternion=quat)]
    for a, b in zip(ours, theirs, strict=True):
        assert a.component_descriptor() == b.component_descriptor()
        assert a.as_arrow_array().equals(b.as_arrow_array())
    t_s, steps = np.arange(7) * 0.002, np.arange(7)
    idx = np.array([0, 3, 6])
    for ours_i, theirs_i in ((rerun_columns.Timelines(t_s, steps).all,
                              [rr.TimeColumn(rerun_columns.TIME, duration=t_s),
                               rr.TimeColumn(rerun_columns.STEP, sequence=steps)]),
                             (rerun_columns.Timelines(t_s, steps).at(idx),
                              [rr.TimeColumn(rerun_columns.TIME, duration=t_s[idx]),
                               rr.TimeColumn(rerun_columns.STEP, sequence=steps[idx])])):
        for a, b in zip(ours_i, theirs_i, strict=True):
            assert a.timeline_name() == b.timeline_name()
            assert a.as_arrow_array().equals(b.as_arrow_array())


def test_crossings_are_marked_as_points_and_text_events(rover_run):
    """Every crossing of e = 0 is one point on the bracket plot (at the adaptive output)
    and one text event, at the step where the crossing count goes up."""
    result, ents = rover_run
    tr = result.trace
    steps = np.flatnonzero(np.diff(tr.crossings, prepend=0) > 0)
    s, _, v = series(ents["rc/bracket/crossings_n"])
    np.testing.assert_array_equal(s, steps)
    np.testing.assert_array_equal(v, tr.extra["f_rc_n"][steps])
    lines = texts(ents["events/crossings"])
    assert len(lines) == len(steps) and all("crossing" in t for t in lines)
    assert len(texts(ents["events/phases"])) == len(result.summary["phases"])


def test_the_3d_scene_has_terrain_bodies_posed_30_times_per_second_and_a_path(rover_run):
    """The 3-D entities exist: a terrain mesh, the chassis and four
    wheels each with a visible geom and a pose at >= 30 frames per simulated second, and
    the path's strips ending where the chassis ends."""
    result, ents = rover_run
    mesh = ents["world/terrain"][0]
    verts = pc.list_flatten(mesh.column("Mesh3D:vertex_positions")).to_numpy(
        zero_copy_only=False)
    assert len(verts) > 100 and len(pc.list_flatten(mesh.column("Mesh3D:triangle_indices")))
    x_end = float(result.trace.extra["x_m"][-1])
    sim_s = result.summary["sim_time_s"]
    for body in ("chassis", "wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"):
        poses = [rb for rb in ents[f"world/rover/{body}"]
                 if "Transform3D:translation" in rb.schema.names]
        rows = sum(rb.num_rows for rb in poses)
        assert rows >= 30 * sim_s, (body, rows, sim_s)
        geoms = [e for e in ents if e.startswith(f"world/rover/{body}/")]
        assert geoms, body
    # the chassis ends where the run's last pose sample has it, and so does the path
    want = result.trace.extra["pose"][-1, :3]
    rows = [rb for rb in ents["world/rover/chassis"] if "Transform3D:translation" in rb.schema.names]
    got = np.asarray(rows[-1].column("Transform3D:translation").to_pylist()[-1][0])
    np.testing.assert_allclose(got, want, atol=1e-4)
    assert got[0] == pytest.approx(x_end, abs=0.1)
    strips = [rb for rb in ents["world/path"] if "LineStrips3D:strips" in rb.schema.names]
    last = strips[-1].column("LineStrips3D:strips").to_pylist()[-1][0][-1]
    np.testing.assert_allclose(last, want, atol=1e-4)


def test_parameters_and_metrics_are_text_documents(rover_run):
    """The scenario's parameters and the final metrics are markdown text documents."""
    result, ents = rover_run
    params = pc.list_flatten(ents["scenario/parameters"][0].column("TextDocument:text"))
    metrics = pc.list_flatten(ents["results/metrics"][0].column("TextDocument:text"))
    assert '"target_mps"' in params[0].as_py() and "rover-uphill" in params[0].as_py()
    m = metrics[0].as_py()
    assert "final_abs_error" in m and f"{result.summary['phases'][0]['iae']:.4g}" in m


def test_the_default_blueprint_is_in_the_file(rover_run, weld_run, tmp_path):
    """The file carries a blueprint store: for the rover a 3-D view in the chassis's frame
    beside time-series views of speed, forces, RC internals and grade; for welding no 3-D
    view."""
    for plant in ("rover", "welding"):
        path = tmp_path / f"{plant}.rrd"
        res = rover_run[0] if plant == "rover" else weld_run[0]
        recording.write([res], path)
        WRITTEN.append(path)
        reader = RrdReader(path)
        assert len(reader.blueprints()) == 1
        views = {}
        for chunk in reader.stream(store=reader.blueprints()[0]).to_chunks():
            rb = chunk.to_record_batch()
            if "ViewBlueprint:class_identifier" in rb.schema.names:
                kind = rb.column("ViewBlueprint:class_identifier").to_pylist()[0][0]
                origin = rb.column("ViewBlueprint:space_origin").to_pylist()[0][0]
                views[origin] = kind
        if plant == "rover":
            assert views["world/rover/chassis"] == "3D"
            for origin in ("speed", "force", "rc/bracket", "rc/state", "grade"):
                assert views[origin] == "TimeSeries", origin
        else:
            assert "3D" not in views.values()
            for origin in ("output", "input", "rc/bracket"):
                assert views[origin] == "TimeSeries", origin


# -- where it goes: default path, --rrd, --no-rrd, bad paths ---------------------------------------
def test_default_recording_is_recordings_scenario_controller(capsys, tmp_path, monkeypatch):
    """Without --rrd the run writes recordings/<scenario>-<controller>.rrd in the working
    directory and names it in the JSON's "recording" field."""
    monkeypatch.chdir(tmp_path)
    s = cli_json(capsys, ["run", "welding-step", *sets(WELD_SHORT), "--controller", "pid"])
    assert s["recording"] == str(Path("recordings") / "welding-step-pid.rrd")
    assert (tmp_path / s["recording"]).is_file()
    WRITTEN.append(tmp_path / s["recording"])
    assert [p.name for p in (tmp_path / "recordings").iterdir()] == ["welding-step-pid.rrd"]


def test_no_rrd_writes_nothing(capsys, tmp_path, monkeypatch):
    """--no-rrd writes no file (no recordings/ folder either) and "recording" is null."""
    monkeypatch.chdir(tmp_path)
    s = cli_json(capsys, ["run", "welding-step", *sets(WELD_SHORT), "--no-rrd"])
    assert s["recording"] is None
    assert list(tmp_path.iterdir()) == []


def test_a_run_without_a_recording_never_imports_rerun(tmp_path):
    """`rcsmflc run --no-rrd` (a rover and a welding run) finishes without importing Rerun:
    a run that records nothing does not pay the ~0.35 s import."""
    code = ("import sys\nfrom rcsmflc.cli import main\n"
            f"assert main(['run', 'welding-step', *{sets(WELD_SHORT)!r}, '--no-rrd', '--quiet']) == 0\n"
            f"assert main(['run', 'rover-uphill', *{sets(ROVER_SHORT)!r}, '--no-rrd', '--quiet']) == 0\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('rerun', 'rerun_bindings')))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120, env={**os.environ, "PYTHONPATH": str(REPO)})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_table_run_ends_with_a_summary_line_naming_the_recording(capsys, tmp_path):
    """Without --json the table is followed by one summary line: verdict and recording."""
    path = tmp_path / "w.rrd"
    assert main(["run", "welding-step", *sets(WELD_SHORT), "--rrd", str(path)]) == 0
    WRITTEN.append(path)
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert "welding-step / rcsmflc" in last and f"recording: {path}" in last


@pytest.mark.parametrize("kind", ["directory", "suffix", "parent-is-file", "unwritable"])
def test_bad_rrd_path_exits_2_before_anything_runs(capsys, tmp_path, kind):
    """An invalid or unwritable --rrd path is a one-line exit 2 naming --rrd, with nothing
    written, and is caught before the run: a scenario that would fail when run (exit 1)
    exits 2 instead."""
    (tmp_path / "file.txt").write_text("x")
    target = {"directory": tmp_path, "suffix": tmp_path / "out.txt",
              "parent-is-file": tmp_path / "file.txt" / "out.rrd",
              "unwritable": Path("/proc/rcsmflc-test.rrd")}[kind]
    before = sorted(tmp_path.rglob("*"))
    capsys.readouterr()
    rc = main(["run", "rover-uphill", *FLIP, "--rrd", str(target),
               "--json"])
    out, err = capsys.readouterr()
    assert rc == 2, err
    assert out == "" and len(err.strip().splitlines()) == 1 and "--rrd" in err
    assert sorted(tmp_path.rglob("*")) == before


# -- faults: a failed run, an interrupted run, a failed write ------------------------------------
def test_failed_run_exits_1_and_records_what_ran(capsys, tmp_path):
    """A run that faults (the rover flips over a sharp drop) exits 1, says where the recording is,
    and the file holds the steps up to the fault and the reason as an error event."""
    path = tmp_path / "fault.rrd"
    capsys.readouterr()
    assert main(["run", "rover-uphill", *FLIP, "--rrd", str(path),
                 "--json"]) == 1
    err = capsys.readouterr().err
    assert "what ran so far" in err and str(path) in err
    WRITTEN.append(path)
    ents = read_rrd(path)
    assert len(series(ents["speed/v_mps"])[0]) >= 1
    assert any(c in t for t in texts(ents["events/stopped"])
               for c in ("flipped", "NaN", "forward speed is"))


@pytest.mark.parametrize("signum, status, said", [
    (signal.SIGINT, 130, "interrupted (Ctrl-C)"), (signal.SIGTERM, 143, "terminated (SIGTERM)")])
def test_ctrl_c_exits_130_and_leaves_a_recording_of_what_ran(tmp_path, signum, status, said):
    """Ctrl-C (SIGTERM) during a long run (sent once its progress shows on stderr) exits 130
    (143), says so, and leaves a complete recording of the steps simulated so far whose
    events/stopped names the signal."""
    path = tmp_path / "interrupted.rrd"
    proc = subprocess.Popen(
        [sys.executable, "-m", "rcsmflc.cli", "run", "rover-rolling", "--set",
         "terrain.rolling_length_m=3000", "--rrd", str(path)],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # progress shows after 2 s (setup included), then once a second: the second line
        # comes when the stepping has been going for a second
        for _ in range(2):
            line = proc.stderr.readline()
            assert "%" in line, line
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == status, err
    assert said.split(" (")[0] in err and str(path) in err and out == ""
    WRITTEN.append(path)
    ents = read_rrd(path)
    steps = len(series(ents["speed/v_mps"])[0])
    assert 1000 < steps < 3000 / 4.2 / 0.002  # something ran, not the whole run
    assert any(said in t for t in texts(ents["events/stopped"]))
    assert [p.name for p in tmp_path.iterdir()] == ["interrupted.rrd"]  # no temp file left


def test_ctrl_c_during_a_compare_exits_130_and_says_how_far_it_got(tmp_path):
    """Ctrl-C during the first controller of a compare exits 130 and says after how many of
    the controllers it stopped, the interrupted one's samples so far kept in the recording
    (an internal error before: a local flag shadowed the function naming the stop)."""
    path = tmp_path / "compare.rrd"
    proc = subprocess.Popen(
        [sys.executable, "-m", "rcsmflc.cli", "compare", "rover-rolling", "--controllers",
         "rcsmflc,pid", "--set", "terrain.rolling_length_m=3000", "--rrd", str(path)],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(2):  # the first controller's progress, once it is stepping
            line = proc.stderr.readline()
            assert "%" in line, line
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted after 1 of 2 controllers" in err and str(path) in err and out == ""
    WRITTEN.append(path)
    assert len(series(read_rrd(path)["speed/v_mps/rcsmflc"])[0]) > 1000


def test_a_write_that_fails_leaves_no_file(weld_run, tmp_path):
    """If writing fails midway (here: a trace that cannot be logged) the error says so and
    neither the target nor a temporary file is left behind."""
    result, _ = weld_run
    # one more measurement than there are sample times: Rerun (strict here) rejects it
    trace = type(result.trace)(**{**result.trace.__dict__,
                                  "y": np.append(result.trace.y, 0.0)})
    bad = type(result)(result.summary, trace, result.scenario)
    path = tmp_path / "broken.rrd"
    with pytest.raises(recording.RecordingError, match="broken.rrd"):
        recording.write([bad], path)
    assert list(tmp_path.iterdir()) == []


# -- compare ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name,short", [("rover-uphill", ROVER_SHORT),
                                        ("welding-step", WELD_SHORT)])
def test_compare_prints_its_table_and_writes_one_recording(capsys, tmp_path, name, short):
    """`rcsmflc compare SCENARIO` runs every controller that applies, prints one row per
    controller with settling time, final error, IAE, overshoot and TV per phase, and
    writes one recording where each controller has its own line in the shared plots."""
    path = tmp_path / "compare.rrd"
    capsys.readouterr()
    assert main(["compare", name, *sets(short), "--rrd", str(path)]) == 0
    out = capsys.readouterr().out
    WRITTEN.append(path)
    names = applicable_controllers(scenarios.load(name, short))
    assert len(names) >= 5
    for header in ("settle s", "final |e|", "IAE", "overshoot", "TV"):
        assert header in out
    rows = [ln.split()[0] for ln in out.splitlines()]
    assert all(n in rows for n in names)
    ents = read_rrd(path)
    y = "speed/v_true_mps" if name == "rover-uphill" else "output/y_true_k_per_s"
    for n in names:
        assert f"{y}/{n}" in ents, n
    if name == "rover-uphill":
        assert all(f"world/rover/{n}/chassis" in ents for n in names)
    assert RrdReader(path).blueprints()


def test_compare_json_is_the_table_as_data(capsys, tmp_path):
    """`compare --json` prints one object: per controller its phases with the table's
    five columns, and the recording's path."""
    path = tmp_path / "c.rrd"
    data = cli_json(capsys, ["compare", "welding-step", *sets(WELD_SHORT), "--controllers",
                             "pid,rcsmflc", "--rrd", str(path)])
    WRITTEN.append(path)
    assert [r["controller"] for r in data["controllers"]] == ["pid", "rcsmflc"]
    assert data["recording"] == str(path)
    for r in data["controllers"]:
        assert set(r["phases"][0]) == {"name", *data["columns"]}


def test_compare_with_a_failing_controller_exits_1_and_says_which(capsys, tmp_path):
    """A comparison in which a controller's run faults still prints the table, that row
    saying why, writes the recording (with what ran), and exits 1 naming the controller."""
    path = tmp_path / "c.rrd"
    capsys.readouterr()
    rc = main(["compare", "rover-uphill", *FLIP, "--controllers",
               "pid,none", "--rrd", str(path)])
    out, err = capsys.readouterr()
    assert rc == 1
    assert out.count("stopped:") == 2 and "pid: run failed" in err and "none: run failed" in err
    WRITTEN.append(path)
    assert "speed/v_mps/pid" in read_rrd(path)


@pytest.mark.parametrize("value,field", [("pid,nope", "--controllers"),
                                         ("pid,pid", "--controllers"), ("pid,", "--controllers")])
def test_compare_bad_controller_list_exits_2(capsys, tmp_path, monkeypatch, value, field):
    """An unknown, repeated or empty name in --controllers exits 2 naming the option, and
    nothing is written."""
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    assert main(["compare", "welding-step", "--controllers", value]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and field in err
    assert list(tmp_path.iterdir()) == []


# -- live viewers --------------------------------------------------------------------------------------
def test_connect_streams_the_recording_to_a_running_viewer(tmp_path, capsys):
    """--connect PORT sends the run to a Rerun gRPC server (here `rerun --serve-grpc
    --save`), which receives the same entities as the file."""
    port = free_port()
    saved = tmp_path / "received.rrd"
    server = subprocess.Popen([str(RERUN), "--serve-grpc", "--port", str(port), "--save",
                               str(saved)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_listening(port)
        s = cli_json(capsys, ["run", "welding-step", *sets(WELD_SHORT), "--no-rrd",
                              "--connect", str(port)])
        assert s["recording"] is None
        time.sleep(0.5)  # let the server write what it received
    finally:
        server.send_signal(signal.SIGINT)
        server.wait(timeout=20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the server's --save file has no footer
        ents = read_rrd(saved)
    assert "output/y_k_per_s" in ents and len(series(ents["output/y_k_per_s"])[0]) == s["steps"]


def test_connect_without_a_viewer_exits_2_before_running(capsys, tmp_path, monkeypatch):
    """--connect to a port nobody listens on is a one-line exit 2; nothing is written."""
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    assert main(["run", "welding-step", "--connect", str(free_port())]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and "--connect" in err
    assert list(tmp_path.iterdir()) == []


def test_spawn_without_a_display_exits_2(capsys, tmp_path, monkeypatch):
    """--spawn on a machine with no display says so in one line (exit 2), at once."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    capsys.readouterr()
    assert main(["run", "welding-step", "--spawn"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "--spawn" in err and len(err.strip().splitlines()) == 1


def test_serve_hosts_the_web_viewer_until_ctrl_c(tmp_path):
    """--serve hosts the web viewer over HTTP and the recording over gRPC after the run,
    prints the viewer's address, and exits 0 on Ctrl-C."""
    grpc_port, web_port = free_ports(2)
    proc = subprocess.Popen(
        [sys.executable, "-m", "rcsmflc.cli", "run", "welding-step", *sets(WELD_SHORT),
         "--no-rrd", "--quiet", "--serve", "--grpc-port", str(grpc_port), "--web-port",
         str(web_port)], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env={**os.environ, "PYTHONPATH": str(REPO)})
    try:
        line = proc.stderr.readline()
        assert "serving the web viewer" in line and f"127.0.0.1:{web_port}" in line, line
        with urllib.request.urlopen(f"http://127.0.0.1:{web_port}/", timeout=10) as resp:
            assert resp.status == 200 and b"<html" in resp.read(4096).lower()
        wait_listening(grpc_port, 5.0)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 0
    assert "welding-step" in out


# -- progress ------------------------------------------------------------------------------------------
def test_progress_stays_silent_for_short_runs_then_reports_percent():
    """Progress writes nothing before its delay, then "label: NN %" lines (no terminal)."""
    import io

    quiet = io.StringIO()
    p = Progress("x/y", stream=quiet, after_s=60.0)
    p(0.5)
    assert quiet.getvalue() == ""
    loud = io.StringIO()
    p = Progress("rover-uphill/pid", stream=loud, after_s=0.0, every_s=0.0)
    p(0.25)
    p(0.5)
    p.done()
    lines = loud.getvalue().splitlines()
    assert lines == [ln for ln in lines if ln.startswith("rcsmflc: rover-uphill/pid:")]
    assert "25 %" in lines[0] and "50 %" in lines[1]


def test_json_and_quiet_runs_print_nothing_on_stderr(capsys, tmp_path):
    """With --json (and with --quiet) a successful run writes nothing to stderr."""
    for flag in ("--json", "--quiet"):
        path = tmp_path / f"q{flag}.rrd"
        capsys.readouterr()
        assert main(["run", "welding-step", *sets(WELD_SHORT), "--rrd", str(path), flag]) == 0
        WRITTEN.append(path)
        assert capsys.readouterr().err == ""


# -- the benchmark tool and the files themselves -----------------------------------------------------
def test_bench_logging_prints_the_three_figures():
    """tools/bench_logging.py --json prints one object with run_s_without, run_s_with and
    their ratio (here on a short rover run, one repeat), and the floor: the same entities
    with two samples each make a smaller file."""
    proc = subprocess.run(
        [sys.executable, "tools/bench_logging.py", "--json", "--repeats", "1",
         *sets(ROVER_SHORT)], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["run_s_without"] > 0 and data["run_s_with"] > 0
    assert data["ratio"] == pytest.approx(data["run_s_with"] / data["run_s_without"])
    assert data["fixed_fraction"] > 0
    assert 0 < data["fixed_rrd_bytes"] < data["rrd_bytes"]


def test_rerun_rrd_verify_accepts_every_recording_the_tests_wrote():
    """`rerun rrd verify` (the SDK's own CLI) accepts every .rrd file written above."""
    files = [p for p in dict.fromkeys(WRITTEN) if p.exists()]
    assert len(files) >= 8, files
    proc = subprocess.run([str(RERUN), "rrd", "verify", *map(str, files)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def _blueprint_rows(path: Path) -> dict[str, dict]:
    reader = RrdReader(path)
    rows = {}
    for chunk in reader.stream(store=reader.blueprints()[0]).to_chunks():
        rb = chunk.to_record_batch()
        for name in rb.schema.names:
            if name.startswith(("EyeControls3D:", "TimeAxis:", "VisibleTimeRanges:")):
                rows.setdefault(name, []).append(rb.column(name).to_pylist()[0])
    return rows


def test_the_blueprint_tracks_the_chassis_and_shows_the_whole_run(rover_run, tmp_path):
    """Read back from the file: the 3-D view sits in the chassis's frame (its origin) with its
    eye a few metres behind and above it, so the eye moves with the robot; and every
    time-series view's data range and x axis are unbounded on both sides (the whole run)."""
    path = tmp_path / "bp.rrd"
    recording.write([rover_run[0]], path)
    WRITTEN.append(path)
    rows = _blueprint_rows(path)
    (eye,), = rows["EyeControls3D:position"]
    assert 2.0 < float(np.linalg.norm(eye)) < 10.0 and eye[0] < 0 and eye[2] > 0
    reader = RrdReader(path)
    origins = {}
    for chunk in reader.stream(store=reader.blueprints()[0]).to_chunks():
        rb = chunk.to_record_batch()
        if "ViewBlueprint:class_identifier" in rb.schema.names:
            origins[rb.column("ViewBlueprint:space_origin").to_pylist()[0][0]] = (
                rb.column("ViewBlueprint:class_identifier").to_pylist()[0][0])
    assert origins["world/rover/chassis"] == "3D"
    axes = rows["TimeAxis:view_range"]
    assert len(axes) >= 8 and all(a == [{"start": None, "end": None}] for a in axes)
    whole = [r for r in rows["VisibleTimeRanges:ranges"]
             if r == [{"timeline": "sim_time", "range": {"start": None, "end": None}}]]
    assert len(whole) == len(axes)


def test_the_drawn_terrain_is_wider_than_the_physics_ground(rover_run):
    from rcsmflc.plants.terrain import HALF_WIDTH_M

    p, _, _, _ = recording_scene.terrain_mesh(rover_run[0].model)
    assert p[:, 1].max() >= recording_scene.DRAWN_HALF_WIDTH_M > HALF_WIDTH_M
