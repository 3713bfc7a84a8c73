"""``rcsmflc compare``'s table fits 100 columns (issue 31 point 6): one block per phase, the
whole-run figures first; ``--wide`` keeps the one wide table."""

from __future__ import annotations

import contextlib
import io

import pytest

from rcsmflc.cli import COMPARE_COLUMNS, COMPARE_WIDTH

#: rover-uphill's three phases on 6 m each: every phase is driven, the runs are short
TINY = ["--set", "terrain.segments.0.length_m=6", "--set", "terrain.segments.1.length_m=6",
        "--set", "terrain.segments.2.length_m=6"]


@pytest.fixture(scope="module")
def tables():
    """The default and the --wide table of a shipped rover comparison (every controller that
    applies, and the heading loop's, whose row names are the longest)."""
    from rcsmflc import cli as cli_module

    out = {}
    for key, extra in (("default", []), ("wide", ["--wide"]),
                       ("heading", ["--heading", "rcsmflc,rcsmflc-faithful,pid,none"])):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
            rc = cli_module.main(["compare", "rover-uphill", *TINY, "--no-rrd", "--quiet", *extra])
        assert rc == 0
        out[key] = buf.getvalue()
    return out


@pytest.mark.parametrize("which", ["default", "heading"])
def test_every_line_of_a_rover_compare_fits_100_columns(tables, which):
    """Every line of the table of a rover comparison (all its controllers, three phases) is at
    most 100 characters, and each phase has its own block with every column's header."""
    text = tables[which]
    assert max(len(ln) for ln in text.splitlines()) <= COMPARE_WIDTH, text
    for phase in ("flat", "uphill-5%", "uphill-10%"):
        assert f"phase {phase}" in text.splitlines()
    assert text.count(COMPARE_COLUMNS[-1][1]) >= 3


def test_wide_is_the_one_table_with_every_phase_side_by_side(tables):
    """``--wide`` prints one header line naming every phase, and one row per controller
    holding all phases' columns (wider than 100 columns on the rover)."""
    lines = tables["wide"].splitlines()
    assert all(p in lines[1] for p in ("flat", "uphill-5%", "uphill-10%"))
    assert lines[2].count("settle s") == 3
    assert max(len(ln) for ln in lines) > COMPARE_WIDTH
