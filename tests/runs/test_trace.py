"""The loops' row recorder (rcsmflc.runs.trace.Recorder): rows added one tuple a step and
rows handed over as arrays (the compiled kernel's) make the same columns."""

from __future__ import annotations

import numpy as np

from rcsmflc.runs.trace import Recorder


class _Law:
    mode, delta, sigma, universe_lo, universe_hi, events, crossings = 1, 0.1, 0.0, 0, 1, 0, 0


def test_blocks_between_tuple_rows_give_the_columns_of_the_same_rows_as_tuples():
    """Ten rows as tuples, blocks and tuples in turn (a block first, two in a row, an empty
    one): every column equals the one the same rows give all as tuples, and ``rows`` counts
    every row."""
    rng = np.random.default_rng(3)
    table = rng.standard_normal((10, 5))
    table[4, 2] = np.nan
    whole, parts = Recorder(_Law(), ("a", "b")), Recorder(_Law(), ("a", "b"))
    for row in table:
        whole.rows.append(tuple(row.tolist()))
    parts.add_block(table[0:2])
    parts.rows.append(tuple(table[2].tolist()))
    parts.add_block(table[3:6])
    parts.add_block(table[6:6])
    parts.add_block(table[6:7])
    for row in table[7:]:
        parts.rows.append(tuple(row.tolist()))
    assert len(parts.rows) == 10
    a, b = whole.columns_as_arrays(), parts.columns_as_arrays()
    assert a.keys() == b.keys() == {"y", "y_true", "u", "a", "b"}
    for name in a:
        assert np.array_equal(a[name], b[name], equal_nan=True), name


def test_a_block_is_copied():
    """The kernel reuses its row buffer: a block handed over keeps its values when the array
    it came from is overwritten."""
    rec = Recorder(_Law())
    buf = np.ones((4, 3))
    rec.add_block(buf[:2])
    buf[:] = 7.0
    assert rec.columns_as_arrays()["y"].tolist() == [1.0, 1.0]
