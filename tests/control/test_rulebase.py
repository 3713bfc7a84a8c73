"""Rule-base formation (issue 16): the fit, the rules file, bad files, and driving with it.

Real runs throughout: welding runs take milliseconds, the rover run is a short rover-uphill.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_close_tree
from rerun.chunk import RrdReader

from rcsmflc.control import rulebase
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

#: a short rover-uphill: 8 m of each grade (three phases, the RC-SMFLC acting throughout)
ROVER_SHORT = ["terrain.segments.0.length_m=8", "terrain.segments.1.length_m=8",
               "terrain.segments.2.length_m=8"]


def drive(path: Path, *extra: str) -> list[str]:
    return ["run", "welding-step", "--controller", "rulebase", "--set",
            f"controller.rulebase.file={path}", "--no-rrd", *extra]


@pytest.fixture(scope="module")
def step_base(tmp_path_factory) -> Path:
    """The rule base extracted from welding-step (the RC-SMFLC run), as a file."""
    from rcsmflc.cli import main

    path = tmp_path_factory.mktemp("rules") / "step.toml"
    assert main(["extract", "welding-step", "--out", str(path), "--no-rrd", "--quiet"]) == 0
    return path


# -- the fit ----------------------------------------------------------------------------------------
def test_a_linear_map_is_reproduced_on_the_grid():
    """Samples of u = a e + b edot + c on a dense regular grid give consequents within
    5 % of one cell's change of u, 0.05 (|a| delta_e + |b| delta_edot), of the map at every
    rule centre (the outer rules' one-sided weights bias them by delta / 24 per input), and
    no rule is filled."""
    a, b, c = -0.8, 0.05, 1.7
    e, edot = np.meshgrid(np.linspace(-2.0, 3.0, 301), np.linspace(-10.0, 20.0, 301))
    e, edot = e.ravel(), edot.ravel()
    rb = rulebase.fit(e, edot, a * e + b * edot + c)
    de = rb.e_centres[1] - rb.e_centres[0]
    dd = rb.edot_centres[1] - rb.edot_centres[0]
    tol = 0.05 * (abs(a) * de + abs(b) * dd)
    want = a * np.asarray(rb.e_centres)[:, None] + b * np.asarray(rb.edot_centres)[None, :] + c
    err = np.abs(np.asarray(rb.table) - want)
    assert err.max() <= tol, (err.max(), tol)
    assert rb.filled_count == 0
    assert math.isclose(np.sum(rb.support), len(e), rel_tol=1e-9)


def test_rules_without_support_are_filled_from_their_neighbours_and_marked():
    """Samples on the diagonal e = edot only leave the off-diagonal corners without support:
    those are marked filled, and each filled consequent lies within the fitted ones' range."""
    x = np.linspace(-1.0, 1.0, 2001)
    rb = rulebase.fit(x, x, 2.0 * x, n_e=5, n_edot=5)
    filled = np.asarray(rb.filled)
    assert filled[0, -1] and filled[-1, 0] and not filled.diagonal().any()
    fitted = np.asarray(rb.table)[~filled]
    assert np.all((np.asarray(rb.table)[filled] >= fitted.min())
                  & (np.asarray(rb.table)[filled] <= fitted.max()))
    assert np.all(np.asarray(rb.support)[filled] < rb.min_support)


# -- the file -----------------------------------------------------------------------------------------
def test_the_rules_file_round_trips(tmp_path):
    """A fitted rule base written and read back is equal in every field (floats exactly)."""
    rng = np.random.default_rng(0)
    e = rng.uniform(-3, 1, 500)
    edot = 25.0 * e + rng.normal(0.0, 5.0, 500)  # correlated: the off-diagonal rules are filled
    rb = rulebase.fit(e, edot, np.sin(e) + 0.01 * edot, 6, 8, edot_filter_s=0.02,
                      provenance={"scenario": "x", "seed": 3, "overrides": ["a.b=1"],
                                  "converged": True})
    back = rulebase.load(rulebase.write(rb, tmp_path / "r.toml"))
    assert back == rb
    assert back.filled_count == rb.filled_count > 0


def write_bad(tmp_path: Path, step_base: Path, old: str, new: str) -> Path:
    text = step_base.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def first_row(step_base: Path) -> str:
    lines = step_base.read_text(encoding="utf-8").splitlines()
    return lines[lines.index("consequents = [") + 1]


def test_a_missing_rules_file_is_refused(refused, tmp_path):
    """A rules file that does not exist: exit 2 naming controller.rulebase.file."""
    refused(drive(tmp_path / "nope.toml"), "controller.rulebase.file", "cannot read")


def test_no_rules_file_is_refused(refused):
    """The rule base without a file: exit 2 naming controller.rulebase.file."""
    refused(["run", "welding-step", "--controller", "rulebase", "--no-rrd"],
            "controller.rulebase.file", "must name a rules file")


def test_a_nan_consequent_is_refused(refused, tmp_path, step_base):
    """A NaN in the consequent table: exit 2 naming the entry."""
    row = first_row(step_base)
    bad = write_bad(tmp_path, step_base, row, "  [nan," + row.split(",", 1)[1])
    refused(drive(bad), "controller.rulebase.file", "rules.consequents[0][0]", "finite")


def test_partitions_that_do_not_increase_are_refused(refused, tmp_path, step_base):
    """Centres of partitions.e out of order: exit 2 naming partitions.e."""
    text = step_base.read_text(encoding="utf-8")
    line = next(ln for ln in text.splitlines() if ln.startswith("e = ["))
    vals = json.loads(line[4:])
    vals[1], vals[2] = vals[2], vals[1]
    bad = write_bad(tmp_path, step_base, line, f"e = {json.dumps(vals)}")
    refused(drive(bad), "controller.rulebase.file", "partitions.e", "must increase strictly")


@pytest.mark.parametrize("what", ["row", "column"])
def test_a_table_of_the_wrong_shape_is_refused(refused, tmp_path, step_base, what):
    """A consequent table with a row missing, or a row with a value missing: exit 2 naming
    rules.consequents and the shape expected."""
    row = first_row(step_base)
    new = "" if what == "row" else "  [" + row.split(",", 1)[1]
    bad = write_bad(tmp_path, step_base, row + "\n", new + ("\n" if new else ""))
    words = ("expected 7 rows",) if what == "row" else ("rules.consequents[0]", "expected 7 values")
    refused(drive(bad), "controller.rulebase.file", *words)


# -- extract and drive ---------------------------------------------------------------------------
def test_the_welding_step_base_drives_welding_step_to_convergence(cli, step_base):
    """Acceptance: the base extracted from welding-step drives welding-step (the real plant)
    to convergence; the rule base acts alone (no events, no integrator)."""
    rc, out, err = cli(drive(step_base, "--json"))
    assert rc == 0, err
    summary = json.loads(out)
    assert summary["controller"] == "rulebase"
    assert summary["converged"] is True, summary["phases"]


def test_extract_reports_the_filled_rules_and_writes_the_rule_surface(cli, tmp_path):
    """``extract``: the reported filled count is the file's, the provenance is the run's, and
    the recording holds the rule surface (a mesh of one vertex per rule) and its table."""
    out_path, rrd = tmp_path / "r.toml", tmp_path / "r.rrd"
    rc, out, err = cli(["extract", "welding-step", "--subsets", "5x6", "--seed", "4", "--set",
                        "phases.0.duration_s=5", "--out", str(out_path), "--rrd", str(rrd),
                        "--json"])
    assert rc == 0, err
    data = json.loads(out)
    rb = rulebase.load(out_path)
    assert data["filled"] == rb.filled_count
    assert (len(rb.e_centres), len(rb.edot_centres)) == (5, 6)
    assert rb.provenance["seed"] == 4 and rb.provenance["overrides"] == ["phases.0.duration_s=5"]
    assert rb.provenance["scenario"] == "welding-step"
    assert rb.provenance["controller"] == "rcsmflc"
    chunks = {c.entity_path.lstrip("/"): c.to_record_batch()
              for c in RrdReader(rrd).stream().to_chunks()}
    mesh = chunks["rules/surface"]
    verts = mesh.column("Mesh3D:vertex_positions")[0]
    assert len(verts) == 30
    assert "rules/table" in chunks and "input/u_kw" in chunks


def test_extract_refuses_bad_options_before_running(refused, tmp_path):
    """``--subsets 1x7`` and ``--out x.txt`` are refused (exit 2), no file written."""
    refused(["extract", "welding-step", "--subsets", "1x7", "--no-rrd"], "--subsets")
    refused(["extract", "welding-step", "--out", str(tmp_path / "x.txt"), "--no-rrd"], "--out")
    assert not list(tmp_path.glob("*.toml"))


def test_on_the_rover_the_rule_base_is_the_adaptive_term(tmp_path):
    """On the rover the rules are fitted to F_RC (not the total force) and, driven, F_RC at
    every step is the rule base's output at the e and edot the adaptive term saw."""
    res = run(scenarios.load("rover-uphill", ROVER_SHORT))
    rb = rulebase.extract(res, 5, 5)
    fitted = np.asarray(rb.table)[~np.asarray(rb.filled)]
    f_rc = res.trace.extra["f_rc_n"]
    assert f_rc.min() <= fitted.min() and fitted.max() <= f_rc.max()
    assert np.array_equal(rulebase.run_samples(res)[2], f_rc[1:])
    assert not np.allclose(f_rc, res.trace.u)  # the PD and the feedforward are not in it
    path = rulebase.write(rb, tmp_path / "rover.toml")
    driven = run(scenarios.load("rover-uphill", ROVER_SHORT + [
        f"controller.rulebase.file={path}"], controller="rulebase"))
    e, edot, u = rulebase.run_samples(driven)
    want = np.array([rb.output(a, b) for a, b in zip(e[1:], edot[1:])])
    assert np.allclose(u[1:], want, rtol=0, atol=1e-9)


def test_the_rule_base_runs_in_compare_and_in_a_sweep(cli, tmp_path, step_base):
    """``compare`` takes the rule base like any controller (one row each), and a sweep over a
    scenario file that names the rules file runs it: every line a result, none an error."""
    rc, out, err = cli(["compare", "welding-step", "--controllers", "rcsmflc,rulebase",
                        "--set", f"controller.rulebase.file={step_base}", "--no-rrd", "--json"])
    assert rc == 0, err
    rows = json.loads(out)["controllers"]
    assert [r["controller"] for r in rows] == ["rcsmflc", "rulebase"]
    scn = tmp_path / "step-rb.toml"
    scn.write_text(f'base = "welding-step"\n[controller.rulebase]\nfile = "{step_base}"\n',
                   encoding="utf-8")
    spec = tmp_path / "rb.toml"
    spec.write_text('scenario = "step-rb.toml"\ncontrollers = ["rulebase"]\n'
                    '[grid]\n"phases.0.duration_s" = [3.0, 6.0]\n', encoding="utf-8")
    rc, out, err = cli(["sweep", str(spec), "--workers", "1", "--out", str(tmp_path / "o.jsonl"),
                        "--quiet"])
    assert rc == 0, err
    lines = [json.loads(ln) for ln in (tmp_path / "o.jsonl").read_text().splitlines()]
    assert len(lines) == 2 and all("result" in ln and ln["controller"] == "rulebase"
                                   for ln in lines)


def test_the_shipped_example_is_what_extract_writes_today(step_base):
    """scenarios/rules/welding-step-rcsmflc.toml (the generic controller tests drive with it)
    is what ``rcsmflc extract welding-step`` writes now: the same comments and keys, every
    value equal, the least-squares singletons to rtol 1e-9 (they differ across machines in
    the 15th digit, ``...129011`` against ``...129003``)."""
    shipped = rulebase.EXAMPLE_RULES.read_text(encoding="utf-8")
    today = step_base.read_text(encoding="utf-8")

    def comments(text):
        return [ln for ln in text.splitlines() if ln.startswith("#")]

    assert comments(shipped) == comments(today)
    assert_close_tree(tomllib.loads(shipped), tomllib.loads(today), rtol=1e-9)
