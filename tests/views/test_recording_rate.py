"""A recording's rows at a bounded rate (issue 31, point 3): real runs, real ``.rrd`` files
read back.

One rover run of 110 s of simulated time at 1 m/s (55,000 physics steps, 6,900 pose
samples: past :data:`rcsmflc.views.rerun_columns.FULL_ROWS`, so the rate applies) is written
at the default rate and at the full rate (``rate_hz = 0``).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import read_rrd, texts

from rcsmflc.runs import laws
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run
from rcsmflc.views import recording
from rcsmflc.views.rerun_columns import FULL_ROWS

LONG = ["speed.target_mps=1.0", "terrain.segments.0.length_m=30",
        "terrain.segments.1.length_m=40", "terrain.segments.2.length_m=40"]
RATE = recording.DEFAULT_RATE_HZ


def most_rows(sim_s: float, rate_hz: float = RATE) -> float:
    """The rows a series of a run of ``sim_s`` may send: the rate over the run, or
    FULL_ROWS if more, and both ends."""
    return max(rate_hz * sim_s, FULL_ROWS) + 2


@pytest.fixture(scope="module")
def long_run(tmp_path_factory):
    res = run(laws.load("rover-uphill", LONG, "rcsmflc"), bodies=True)
    folder = tmp_path_factory.mktemp("rate")
    bounded, full = folder / "bounded.rrd", folder / "full.rrd"
    recording.write([res], bounded)
    recording.write([res], full, rate_hz=0)
    return res, read_rrd(bounded), read_rrd(full)


def rows(batches, column: str) -> np.ndarray:
    """The sim_time (s) of every timed row of an entity that holds ``column``."""
    got = [rb.column("sim_time").to_numpy().astype("timedelta64[ns]").astype(np.int64) * 1e-9
           for rb in batches if column in rb.schema.names and "sim_time" in rb.schema.names]
    return np.sort(np.concatenate(got)) if got else np.zeros(0)


def scalars(batches) -> np.ndarray:
    return np.concatenate([np.asarray(rb.column("Scalars:scalars").to_pylist(),
                                      dtype=float).ravel()
                           for rb in batches if "sim_time" in rb.schema.names])


def test_the_run_is_long_enough_for_the_rate(long_run):
    """The run has more pose samples and steps than FULL_ROWS (else nothing is cut)."""
    res, _, _ = long_run
    assert len(res.trace.extra["pose_step"]) > FULL_ROWS
    assert res.summary["steps"] > 10 * FULL_ROWS


def test_poses_are_at_most_the_rate_and_every_pose_at_full_rate(long_run):
    """The chassis's Transform3D rows: at most RATE per simulated second (or FULL_ROWS over
    the run, plus both ends) by default, about half the 62.5 Hz pose samples here, and one
    per pose sample at rate 0."""
    res, bounded, full = long_run
    sim_s = res.summary["sim_time_s"]
    t_b = rows(bounded["world/rover/chassis"], "Transform3D:translation")
    t_f = rows(full["world/rover/chassis"], "Transform3D:translation")
    assert len(t_f) == len(res.trace.extra["pose_step"])
    assert 0.4 * len(t_f) <= len(t_b) <= most_rows(sim_s)
    assert t_b[-1] == pytest.approx(t_f[-1], abs=1e-9)  # the last pose is kept


def test_dense_series_are_at_most_the_rate_and_keep_their_envelope(long_run):
    """speed/v_true_mps: at most RATE rows per simulated second (or FULL_ROWS over the run)
    by default, one per step at rate 0; the bounded series keeps the full one's largest and
    smallest value exactly."""
    res, bounded, full = long_run
    sim_s = res.summary["sim_time_s"]
    v_b, v_f = scalars(bounded["speed/v_true_mps"]), scalars(full["speed/v_true_mps"])
    assert len(v_f) == res.summary["steps"]
    assert len(v_b) <= most_rows(sim_s)
    assert v_b.max() == v_f.max() and v_b.min() == v_f.min()


def test_events_and_phase_markers_are_kept_exactly(long_run):
    """events/phases and events/crossings hold the same lines at the same times at either
    rate."""
    _, bounded, full = long_run
    for path in ("events/phases", "events/crossings"):
        assert texts(bounded[path]) == texts(full[path]) and texts(full[path]), path
        assert np.array_equal(rows(bounded[path], "TextLog:text"),
                              rows(full[path], "TextLog:text")), path


def test_a_short_run_keeps_every_sample(tmp_path):
    """welding-step (1,500 samples, under FULL_ROWS) is recorded at every sample at the
    default rate: its true output has one row per sample, equal to the run's."""
    res = run(laws.load("welding-step"))
    assert len(res.trace.t_s) <= FULL_ROWS
    path = tmp_path / "w.rrd"
    recording.write([res], path)
    y = scalars(read_rrd(path)["output/y_true_k_per_s"])
    assert np.array_equal(y, np.asarray(res.trace.y_true, dtype=float))


def test_the_scenario_key_sets_the_rate(tmp_path):
    """`--set recording.rate_hz=0` (the scenario's [recording] section) writes every pose
    sample, and recording.rate_hz = 10 at most 10 a simulated second (or FULL_ROWS)."""
    full = laws.load("rover-uphill", [*LONG, "recording.rate_hz=0"], "rcsmflc")
    slow = laws.load("rover-uphill", [*LONG, "recording.rate_hz=10"], "rcsmflc")
    assert recording.rate_of(run(scenarios.load("welding-step"))) == RATE
    for scn, check in ((full, lambda n, res: n == len(res.trace.extra["pose_step"])),
                       (slow, lambda n, res: n <= most_rows(res.summary["sim_time_s"], 10))):
        res = run(scn, bodies=True)
        path = tmp_path / "r.rrd"
        recording.write([res], path)
        n = len(rows(read_rrd(path)["world/rover/chassis"], "Transform3D:translation"))
        assert check(n, res), n


def test_a_comparison_shares_the_rate_among_its_runs(tmp_path):
    """At recording.rate_hz = 100 one run's recording keeps every 62.5 Hz pose sample, while
    a comparison of two runs writes each at 50 Hz (at most 50 a simulated second, or
    FULL_ROWS): the comparison stays about one run's size."""
    runs = [run(laws.load("rover-uphill", [*LONG, "recording.rate_hz=100"], ctl), bodies=True)
            for ctl in ("rcsmflc", "pid")]
    one, both = tmp_path / "one.rrd", tmp_path / "both.rrd"
    recording.write(runs[:1], one)
    recording.write(runs, both, names=["rcsmflc", "pid"])
    poses = len(runs[0].trace.extra["pose_step"])
    sim_s = runs[0].summary["sim_time_s"]
    assert most_rows(sim_s, 50) < poses  # else the shared rate would cut nothing
    assert len(rows(read_rrd(one)["world/rover/chassis"], "Transform3D:translation")) == poses
    for ctl, res in zip(("rcsmflc", "pid"), runs):
        n = len(rows(read_rrd(both)[f"world/rover/{ctl}/chassis"], "Transform3D:translation"))
        assert 0.5 * len(res.trace.extra["pose_step"]) <= n <= most_rows(sim_s, 50), (ctl, n)
