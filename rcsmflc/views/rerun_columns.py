"""Rerun's columns, the small typed ``log_*`` helpers every recording part uses.

One series goes to Rerun as one column batch (``send_columns``), never a ``log`` call per
sample; :class:`Timelines` holds a run's two index columns (``sim_time``, ``step``)
converted once.
"""

from __future__ import annotations

import math

import numpy as np
import pyarrow as pa
import rerun as rr

TIME = "sim_time"
STEP = "step"
#: one colour per controller in comparisons (and per series in a single run)
PALETTE = np.array([
    [31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
    [140, 86, 75], [227, 119, 194], [127, 127, 127], [188, 189, 34], [23, 190, 207],
], dtype=np.uint8)


# -- small typed helpers, one per kind of thing logged ------------------------------------------
def change_points(values: np.ndarray) -> np.ndarray:
    """Indices of the samples next to a change of value, and the two ends (NaN == NaN).

    A sample is dropped only inside a run of equal values, where it equals both
    neighbours: the polyline through the kept rows is the per-step polyline, and a
    latest-at query at any step gives that step's value, so nothing is lost.
    """
    n = len(values)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    a, b = values[1:], values[:-1]
    changed = a != b
    if values.dtype.kind == "f":
        changed &= ~(np.isnan(a) & np.isnan(b))
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    keep[1:] |= changed   # first sample of a new value
    keep[:-1] |= changed  # last sample of the old one: the jump is drawn as a step
    return np.flatnonzero(keep)


class _Arrow:
    """A ready pyarrow array under Rerun's column protocols: ``TimeColumnLike`` (with a
    timeline ``name``) and ``ComponentBatchLike``."""

    __slots__ = ("name", "array")

    def __init__(self, array: pa.Array, name: str = "") -> None:
        self.name, self.array = name, array

    def timeline_name(self) -> str:
        return self.name

    def as_arrow_array(self) -> pa.Array:
        return self.array


#: rows a series sends whatever the rate: a run this short is logged at every sample
FULL_ROWS = 5000


class Timelines:
    """The ``sim_time`` and ``step`` index columns of a run's samples, converted once, and
    the rate they may be logged at.

    All the series of a run share them, and :meth:`at` picks the samples a change-point
    series keeps.  Rerun's ``rr.TimeColumn`` would convert its input again for every
    series: a fifth of the write, measured, for the same columns.

    ``rate_hz`` (0: every sample) bounds the rows a series or a pose sends per simulated
    second (:meth:`rows`, :meth:`thinned`), so that a recording's size grows with the run's
    simulated time, not with its step count; samples that fit :data:`FULL_ROWS` rows are
    all kept.
    """

    def __init__(self, t_s: np.ndarray, steps: np.ndarray, rate_hz: float = 0.0) -> None:
        t_s = self._t = np.asarray(t_s, dtype=np.float64)
        # the conversion rr.TimeColumn(duration=seconds) does, once
        self._ns = (t_s * 1e9).astype("timedelta64[ns]")
        self._steps = np.asarray(steps, dtype=np.int64)
        self.all = self._columns(self._ns, self._steps)
        self.rate_hz = float(rate_hz)
        n = len(t_s)
        #: mean spacing of the samples, s (they are evenly spaced: steps of one loop)
        self.period_s = float(t_s[-1] - t_s[0]) / (n - 1) if n > 1 else 0.0

    def __len__(self) -> int:
        return len(self._steps)

    def at(self, idx: np.ndarray) -> list[_Arrow]:
        """The index columns of the samples ``idx`` (positions into this run's samples)."""
        return self._columns(self._ns[idx], self._steps[idx])

    def _per_row(self, rows_per_bucket: int) -> int:
        """Samples per bucket that send ``rows_per_bucket`` rows within the rate (1: all).

        A short run keeps every sample: the rate is at least :data:`FULL_ROWS` over the
        run's span, so only a series longer than that is cut."""
        n = len(self)
        if self.rate_hz <= 0.0 or self.period_s <= 0.0 or n <= FULL_ROWS:
            return 1
        rate = max(self.rate_hz, FULL_ROWS / (self.period_s * (n - 1)))
        return max(1, math.ceil(rows_per_bucket / (rate * self.period_s) - 1e-9))

    def budget(self) -> int:
        """Most rows a series of these samples sends: the rate times the run's span, and
        both ends (every sample at rate 0)."""
        n = len(self)
        m = self._per_row(1)
        return n if m == 1 else min(n, math.ceil(n / m) + 2)

    def rows(self, values: np.ndarray) -> np.ndarray | None:
        """The samples a series that changes too often for the rate keeps: in each bucket
        of ``2 / rate_hz`` s its smallest and its largest sample (in time order), and both
        ends; None when every sample fits the rate.

        The envelope of the drawn line (every peak and trough of the bucket width) is the
        per-step line's; what is lost is the order of the values inside a bucket.
        """
        n = len(values)
        m = self._per_row(2)
        if m <= 2 or n <= m:
            return None
        nb = n // m
        body = values[: nb * m].reshape(nb, m)
        base = np.arange(nb) * m
        parts = [base + np.argmin(body, axis=1), base + np.argmax(body, axis=1), [0, n - 1]]
        if nb * m < n:  # the partial bucket at the end
            tail = values[nb * m:]
            parts.append([nb * m + int(np.argmin(tail)), nb * m + int(np.argmax(tail))])
        return np.unique(np.concatenate(parts).astype(np.int64))

    def thinned(self) -> tuple[Timelines, np.ndarray]:
        """These samples cut to the rate (every j-th, the last kept) for what cannot be
        enveloped (poses), and the positions kept; ``(self, all)`` when they fit."""
        n = len(self)
        j = self._per_row(1)
        if j == 1:
            return self, np.arange(n)
        idx = np.arange(0, n, j)
        if idx[-1] != n - 1:
            idx = np.append(idx, n - 1)
        return Timelines(self._t[idx], self._steps[idx]), idx

    @staticmethod
    def _columns(ns: np.ndarray, steps: np.ndarray) -> list[_Arrow]:
        return [_Arrow(pa.array(ns, pa.duration("ns")), TIME),
                _Arrow(pa.array(steps, pa.int64()), STEP)]


_SCALARS = rr.Scalars.descriptor_scalars()
TRANSLATION = rr.Transform3D.descriptor_translation()
QUATERNION = rr.Transform3D.descriptor_quaternion()


def _column(descriptor, array: pa.Array) -> rr.ComponentColumn:
    """One element of ``array`` per row."""
    return rr.ComponentColumn(descriptor, _Arrow(array),
                              offsets=np.arange(len(array) + 1, dtype=np.int32))


def scalar_column(values: np.ndarray) -> rr.ComponentColumn:
    """One scalar per row: what ``rr.Scalars.columns(scalars=values)`` sends, built straight
    from the array (that call's generic conversions were a tenth of the write)."""
    return _column(_SCALARS, pa.array(np.ascontiguousarray(values, dtype=np.float64)))


def vector_column(descriptor, values: np.ndarray) -> rr.ComponentColumn:
    """One float32 vector per row (rows of ``values``), Rerun's layout of a 3-D vector or a
    quaternion component."""
    values = np.ascontiguousarray(values, dtype=np.float32)
    width = values.shape[1]
    kind = pa.list_(pa.field("item", pa.float32(), nullable=False), width)
    return _column(descriptor, pa.FixedSizeListArray.from_arrays(pa.array(values.ravel()),
                                                                 type=kind))


def log_series_style(rec: rr.RecordingStream, path: str, name: str, color,
                     width: float = 1.5) -> None:
    """The legend name and colour of one series (static)."""
    rec.log(path, rr.SeriesLines(names=name, colors=color, widths=width), static=True)


def log_scalar_series(rec: rr.RecordingStream, path: str, index: Timelines,
                      values: np.ndarray, dense: bool = False) -> int:
    """One series as one column batch: every sample (``dense``), or its change points only,
    within the rate of ``index`` (:meth:`Timelines.rows`).

    A change-point series whose changes fit the rate keeps them exactly (the RC-SMFLC's
    state, the saturation flag); one that changes more often (forces, torque), and a dense
    one, keep their envelope at the rate.  ``index`` holds the run's timelines of every
    sample.  Returns the number of rows sent.
    """
    values = np.asarray(values, dtype=np.float64)
    idx = None
    if not dense:
        idx = change_points(values)
        if len(idx) == len(values):  # changes every sample (forces, torque): nothing to drop
            idx = None
    if idx is None or len(idx) > index.budget():
        idx = index.rows(values)
    if idx is None:
        indexes = index.all
    else:
        indexes, values = index.at(idx), values[idx]
    rec.send_columns(path, indexes=indexes, columns=[scalar_column(values)])
    return len(values)


def log_points_series(rec: rr.RecordingStream, path: str, name: str, color, index: Timelines,
                      idx: np.ndarray, values: np.ndarray) -> None:
    """Marks at the samples ``idx`` (a scalar series drawn as points, e.g. the crossings)."""
    rec.log(path, rr.SeriesPoints(names=name, colors=color, markers="circle", marker_sizes=4.0),
            static=True)
    rec.send_columns(path, indexes=index.at(idx), columns=[scalar_column(values)])


def log_text_events(rec: rr.RecordingStream, path: str, index: Timelines, idx: np.ndarray,
                    texts: list[str], level: str = "INFO") -> None:
    """One TextLog row per event (at the samples ``idx``), in one batch."""
    if len(texts) == 0:
        return
    rec.send_columns(path, indexes=index.at(idx),
                     columns=rr.TextLog.columns(text=texts, level=[level] * len(texts)))


def log_document(rec: rr.RecordingStream, path: str, markdown: str) -> None:
    """A static markdown document."""
    rec.log(path, rr.TextDocument(markdown, media_type=rr.MediaType.MARKDOWN), static=True)
