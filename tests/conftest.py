"""Shared fixtures of the controller, fuzzy and CLI tests.

* ``controller_name`` is parametrized over every registered controller
  (:func:`rcsmflc.control.base.names`), ``welding_scenario`` over every built-in scenario of
  the welding process: plant ``welding`` (the cooling rate) or ``lti`` (the shipped lti
  scenarios are its other thermal outputs, NS and HZ), read from ``scenarios/`` at
  collection time.
* ``cli`` runs :func:`rcsmflc.cli.main` in-process (fast) and returns ``(rc, stdout, stderr)``;
  ``cli_json`` runs ``rcsmflc run ... --json`` in-process and returns the parsed object.
* ``run_cli`` runs the real command line in a subprocess (``python -m rcsmflc.cli``).
* ``refused`` runs a command that must be refused as bad input (exit 2, one line, no file).
* ``scenario_phases`` gives a built-in scenario's phases with their resolved start/end
  set-points (a phase without ``start`` starts at the previous phase's end, or ``y0``).
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
import pytest
from hypothesis import HealthCheck, Phase, settings
from rerun.chunk import RrdReader

from rcsmflc import cli as cli_module
from rcsmflc.resources import ROOT
from rcsmflc.control import base as controllers
from rcsmflc.runs import scenario as scenarios

# Controller updates are microseconds, but the first call of a test pays imports: no deadline.
# No "explain" phase: its line tracing of a failing example costs tens of seconds per test.
_COMMON = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow],
               phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink])
settings.register_profile("rcsmflc", **_COMMON)
# ``pytest --hypothesis-profile=thorough`` runs 20x more examples.
settings.register_profile("thorough", max_examples=2000, **_COMMON)
# ``--hypothesis-profile=fresh``: as a first run on a clean checkout (no example database).
settings.register_profile("fresh", database=None, **_COMMON)
settings.load_profile("rcsmflc")


def required_params(name: str) -> dict:
    """What controller ``name`` cannot be built without (its ``REQUIRED_EXAMPLE``: the rule
    base's rules file, the shipped example); nothing for the others."""
    return dict(controllers.get(name).REQUIRED_EXAMPLE)


def required_overrides(name: str) -> list[str]:
    """:func:`required_params` as ``--set`` assignments."""
    return [f"controller.{name}.{k}={v}" for k, v in required_params(name).items()]


def welding_scenario_names() -> list[str]:
    """Built-in scenarios of a discrete plant: the welding model and the lti plant (every
    shipped lti scenario is a thermal output of the welding process)."""
    out = []
    for name, path in scenarios.builtin().items():
        try:
            raw, _ = scenarios.load_raw(str(path))
        except scenarios.ConfigError:
            out.append(name)  # unreadable: let the test that runs it report the error
            continue
        if raw.get("plant", "welding") in scenarios.DISCRETE_PLANTS:
            out.append(name)
    return out


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "controller_name" in metafunc.fixturenames:
        metafunc.parametrize("controller_name", controllers.names())
    if "welding_scenario" in metafunc.fixturenames:
        metafunc.parametrize("welding_scenario", welding_scenario_names())


@pytest.fixture
def cli(capsys):
    """Call ``rcsmflc.cli.main(argv)`` in-process; returns ``(rc, stdout, stderr)``."""

    def call(argv: list[str]) -> tuple[int, str, str]:
        capsys.readouterr()  # drop anything printed before
        try:
            rc = cli_module.main(list(argv))
        except SystemExit as exc:  # argparse errors exit through SystemExit
            rc = exc.code if isinstance(exc.code, int) else 1
        out, err = capsys.readouterr()
        return rc, out, err

    return call


@pytest.fixture
def cli_json(cli):
    """``rcsmflc run SCENARIO ARGS... --json`` in-process: asserts exit 0, returns the object."""

    def call(scenario: str, *args: str) -> dict:
        rc, out, err = cli(["run", scenario, *args, "--json"])
        assert rc == 0, f"exit {rc}: {err.strip()}"
        lines = [ln for ln in out.splitlines() if ln.strip()]
        assert len(lines) == 1, f"--json must print exactly one line, got {len(lines)}"
        return json.loads(lines[0])

    return call


@pytest.fixture
def run_cli(tmp_path):
    """Run ``python -m rcsmflc.cli ARGS...`` in a subprocess; returns the CompletedProcess."""

    def call(args: list[str]) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "rcsmflc.cli", *args],
            capture_output=True, text=True, cwd=tmp_path, timeout=120,
        )

    return call


@pytest.fixture
def scenario_phases():
    """``phases(name)`` -> list of ``(index, name, start, end)`` of a built-in scenario.

    Fails the calling test (not skips) when the scenario is not in ``scenarios/``.
    """

    def phases(name: str) -> list[tuple[int, str, float, float]]:
        if name not in scenarios.builtin():
            pytest.fail(f"scenario {name!r} is missing from scenarios/ "
                        f"(built-in: {', '.join(scenarios.builtin())})")
        scn = scenarios.load(name)
        prev = scn.plant_section.y0
        out = []
        for i, ph in enumerate(scn.phases):
            start = prev if ph.start is None else ph.start
            out.append((i, ph.name or f"phase-{i}", float(start), float(ph.end)))
            prev = ph.end
        return out

    return phases


#: longest one-line error message a bad input may give, characters
MAX_MESSAGE_CHARS = 250


@pytest.fixture
def refused(cli, tmp_path):
    """``refused(argv, *words)``: ``rcsmflc ARGV`` exits 2 with one short line on stderr
    holding every word, prints nothing on stdout and writes no recording (the default one
    included); returns the line."""

    def call(argv: list[str], *words: str) -> str:
        rc, out, err = cli(argv)
        lines = err.strip().splitlines()
        assert rc == 2, f"exit {rc}: {err.strip()}"
        assert out == "" and len(lines) == 1 and "Traceback" not in err, err
        # The user's own path is theirs; the length bound is on what we add around it, so
        # the check holds in a checkout of any depth.
        short = lines[0].replace(str(ROOT), "<checkout>").replace(str(tmp_path), "<tmp>")
        assert len(short) <= MAX_MESSAGE_CHARS, lines[0]
        for w in words:
            assert w in lines[0], f"{w!r} not in: {lines[0]}"
        assert not (tmp_path / "recordings").exists() and not list(tmp_path.rglob("*.rrd"))
        return lines[0]

    return call


@pytest.fixture(autouse=True)
def _recordings_in_tmp(tmp_path, monkeypatch):
    """Runs write their default recording under ``recordings/`` of the working directory:
    keep the test session's files out of the checkout."""
    monkeypatch.chdir(tmp_path)


# -- reading recordings back (tests/views, tests/plants) ----------------------------------------
def read_rrd(path: Path) -> dict[str, list[pa.RecordBatch]]:
    """Entity path (without the leading /) -> the record batches of its chunks."""
    out: dict[str, list[pa.RecordBatch]] = defaultdict(list)
    for chunk in RrdReader(path).stream().to_chunks():
        out[chunk.entity_path.lstrip("/")].append(chunk.to_record_batch())
    return out


def texts(batches) -> list[str]:
    """The text lines of an entity's TextLog rows."""
    return [t for rb in batches if "TextLog:text" in rb.schema.names
            for t in pc.list_flatten(rb.column("TextLog:text")).to_pylist()]


def assert_close_tree(expected, actual, rtol: float = 1e-9, where: str = "") -> None:
    """``actual`` equals ``expected`` (parsed JSON or TOML) in every key, length, string and
    integer, and every float to a relative tolerance ``rtol``: float output differs across
    machines in its last digits (BLAS, CPUs), so no test compares it to the last digit."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and sorted(actual) == sorted(expected), where
        for k in expected:
            assert_close_tree(expected[k], actual[k], rtol, f"{where}.{k}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), where
        for i, (a, b) in enumerate(zip(expected, actual)):
            assert_close_tree(a, b, rtol, f"{where}[{i}]")
    elif isinstance(expected, float) and not isinstance(actual, bool):
        assert isinstance(actual, (int, float)), where
        assert actual == pytest.approx(expected, rel=rtol, abs=0, nan_ok=True), where
    else:
        assert actual == expected, where


def strip_wall_clock(line: dict) -> dict:
    """A sweep's result line (a copy) without the wall-clock fields, the only ones that
    differ between two runs of one task."""
    from rcsmflc.runs import sweep

    line = json.loads(json.dumps(line))
    for k in sweep.WALL_CLOCK_FIELDS:
        line.get("result", {}).pop(k, None)
    return line
