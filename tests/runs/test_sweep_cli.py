"""A sweep varied from the command line (issue 31 point 7): ``rcsmflc sweep SPEC --set
KEY=VALUE`` applies to every run and is checked as ``run --set`` is; ``--limit N`` runs the
first N tasks in the spec's order.  Short welding runs, real processes."""

from __future__ import annotations

import json

import pytest

from rcsmflc.runs import sweep

#: 2 controllers x 3 seeds = 6 tasks of a welding step (shortened by --set in the tests)
SPEC = ('scenario = "welding-step"\ncontrollers = ["rcsmflc", "pid"]\nseeds = 3\n'
        '[grid]\n"welding.noise_std" = [0.0]\n')
SHORT = ["--set", "phases.0.duration_s=2.0"]


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SPEC, encoding="utf-8")
    return path


def _lines(path):
    return [json.loads(ln) for ln in path.read_text().splitlines() if ln.strip()]


def test_limit_runs_the_first_tasks_in_the_specs_order(cli, spec, tmp_path):
    """``--limit 4`` writes the lines of the spec's first four tasks, in that order."""
    out = tmp_path / "o.jsonl"
    rc, _, err = cli(["sweep", str(spec), *SHORT, "--limit", "4", "--workers", "1",
                      "--out", str(out), "--quiet"])
    assert rc == 0, err
    first = [t.id for t in sweep.load_spec(spec, SHORT[1:]).tasks[:4]]
    assert [ln["task"] for ln in _lines(out)] == first


def test_set_applies_to_every_run(cli, spec, tmp_path):
    """``--set phases.0.duration_s=2`` reaches every run (each result's step lasts 2 s, the
    scenario's 15 s otherwise), and every line records the assignment."""
    out = tmp_path / "o.jsonl"
    rc, _, err = cli(["sweep", str(spec), *SHORT, "--workers", "2", "--out", str(out),
                      "--quiet"])
    assert rc == 0, err
    lines = _lines(out)
    assert len(lines) == 6
    for ln in lines:
        assert ln["set"] == ["phases.0.duration_s=2.0"]
        assert ln["result"]["phases"][0]["end_s"] == pytest.approx(2.0, abs=1e-9)
    plain = sweep.load_spec(spec).tasks
    assert {t.id for t in plain}.isdisjoint(ln["task"] for ln in lines)  # another run: another id


@pytest.mark.parametrize("assignment,words", [
    ("welding.nope=1", ["welding", "nope"]),
    ("welding.u_max=-1", ["u_max"]),
    ("rover.payload_kg=1", ["rover", "welding"]),
    ("welding.noise_std=0.1", ["welding.noise_std", "grid"]),
    ("noequals", ["--set", "KEY=VALUE"]),
])
def test_a_bad_set_is_refused_before_anything_runs(refused, spec, tmp_path, assignment, words):
    """A ``--set`` the scenario refuses (an unknown key, a value out of range, a section of the
    other plant), one the spec itself varies, or one that is no assignment: exit 2, one line
    naming it, no results file."""
    out = tmp_path / "o.jsonl"
    refused(["sweep", str(spec), "--set", assignment, "--out", str(out)], *words)
    assert not out.exists()


def test_limit_must_be_positive(refused, spec):
    """``--limit 0`` is refused naming ``--limit``."""
    refused(["sweep", str(spec), "--limit", "0"], "--limit")


def test_a_scenario_file_is_not_a_spec(refused):
    """The shipped scenarios live in scenarios/, the specs in scenarios/sweeps/: a sweep of a
    scenario file is refused naming its first key that no spec has."""
    refused(["sweep", str(sweep.scenarios.builtin()["welding-lti"])], "unknown key", "spec")
