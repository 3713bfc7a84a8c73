"""Rule-base formation (Section 5.3): a Sugeno rule base from a run, and driving with it.

A run's samples ``(e, edot, u)`` give a memoryless rule base

    IF e = E_i AND edot = Edot_j THEN u = U_ij          (Sugeno rules, singleton consequents)

over a grid of triangular subsets (:class:`rcsmflc.control.fuzzy.Partition`: ``n`` equal segments of
the observed range, a subset centred on each, the outer ones shoulders).  Each consequent is
the weighted least-squares singleton with the memberships as weights,

    U_ij = argmin_U  sum_k w_ij(k) (u_k - U)^2  =  sum_k w_ij(k) u_k / sum_k w_ij(k),
    w_ij(k) = mu_i(e_k) mu_j(edot_k)                   (product inference, as eq. 45),

so every consequent is a value the law applied.  ``support_ij = sum_k w_ij(k)`` counts the
samples behind a rule (in sample-equivalents: the supports sum to the samples fitted).  A rule
whose support is below ``min_support`` (``min_support_frac`` of the samples fitted, 0.1 % by
default) is *filled*: its consequent is the mean of its filled-or-supported 4-neighbours,
pass after pass outward from the data; the file marks it.

Definitions, the same as the laws':

* ``e = y - y_d``: the measured output the controller saw at that sample minus the set-point;
* ``edot``: the backward difference of e over one sample, ``(e_k - e_{k-1}) / dt``, optionally
  low-passed with time constant ``edot_filter_s`` (:class:`rcsmflc.control.baselines.Differentiator`,
  the faithful RC-SMFLC's and the baselines' ``edot``); 0 at the first sample;
* ``u``: the controller's output; on the rover the hybrid's adaptive term F_RC (N) only, the
  PD and the feedforward around it not being part of the rule base.

Which samples are fitted (``fit``): ``"reached"`` (default) from the first sample where e has
changed sign (or is 0) on; ``"all"`` every sample.  Before the error first crosses zero the
law's output is its search from its initial value (the RC-SMFLC's ramps from the input that
held the plant at rest, a PI's integral winding up): it depends on how long the search has
run, not on (e, edot); fitted, it teaches "at e = -50 K/s apply 0 kW" (the law's first
sample): the far rules' consequents are pulled toward where the law started, not toward
what the state calls for (docs/results.md measures both fits).

The ``rulebase`` controller drives with such a file (``controller.rulebase.file``): the same
edot, the rule base inferred with eq. (45) (:func:`rcsmflc.control.fuzzy.infer_grid`); on the rover it
is the hybrid's adaptive term.  It has no memory, hence no integrator: it reproduces the law
where it was learnt and leaves a steady error where the needed u differs.
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from ..config import ConfigError, require, show
from ..resources import EXAMPLE_RULES  # written by ``rcsmflc extract welding-step --out
from .base import Controller
from .baselines import Differentiator
from .fuzzy import MAX_SUBSETS, Partition, infer_grid, triangular_degrees

#                                       scenarios/rules/welding-step-rcsmflc.toml --no-rrd``
#: version of the rules file's layout
FORMAT = 1
#: default grid: 7 subsets of e by 7 of edot (the paper's n = 7)
DEFAULT_SUBSETS = 7
#: default "little support": below this fraction of the fitted samples a rule is filled
DEFAULT_MIN_SUPPORT_FRAC = 1e-3
FITS = ("reached", "all")
EDOT_DEFINITION = ("backward difference of e over one sample, (e_k - e_{k-1}) / dt, low-passed "
                   "with time constant filter_s (0 = none); 0 at the first sample")


class ExtractError(RuntimeError):
    """The run gave nothing to fit (exit status 1: the input was valid, the run was not)."""


@dataclass
class RuleBase:
    """A Sugeno rule base over a grid of triangular subsets of e and edot.

    Attributes
    ----------
    e_centres, edot_centres : tuple of float
        Strictly increasing centres of the subsets of e (output units) and edot (units/s).
    table : tuple of tuple of float
        ``table[i][j]`` = U of the rule ``IF e = E_i AND edot = Edot_j`` (plant-input units).
    support : tuple of tuple of float
        Sample-equivalents behind each rule (see the module docstring).
    filled : tuple of tuple of bool
        True where the consequent was filled from the neighbours, not fitted.
    edot_filter_s : float
        Low-pass time constant of edot, s (0 = the plain backward difference).
    min_support : float
        The support below which a rule was filled.
    provenance : dict
        Where the base came from: scenario, plant, controller, seed, overrides, samples.
    """

    e_centres: tuple[float, ...]
    edot_centres: tuple[float, ...]
    table: tuple[tuple[float, ...], ...]
    support: tuple[tuple[float, ...], ...] = ()
    filled: tuple[tuple[bool, ...], ...] = ()
    edot_filter_s: float = 0.0
    min_support: float = 0.0
    provenance: dict = field(default_factory=dict)

    @property
    def filled_count(self) -> int:
        """Number of rules filled from their neighbours."""
        return sum(sum(row) for row in self.filled)

    def output(self, e: float, edot: float) -> float:
        """The rule base's u at ``(e, edot)``: product inference, centre of gravity (eq. 45)."""
        return infer_grid(triangular_degrees(e, self.e_centres),
                          triangular_degrees(edot, self.edot_centres), self.table)


# -- samples of a run ---------------------------------------------------------------------------
def run_samples(result, edot_filter_s: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(e, edot, u)`` per sample of a run, as the controller saw and gave them.

    The trace's row k holds the output measured *after* u_k; the controller computed u_k from
    the row before, so e_k = y_{k-1} - y_d(k), and sample 0, with no measurement before it in
    the trace, is left out.  u is the trace's u, or on the rover the adaptive term F_RC.
    """
    tr = result.trace
    dt = float(tr.t_s[1] - tr.t_s[0]) if len(tr.t_s) > 1 else 1.0
    u = tr.extra["f_rc_n"] if result.summary["plant"] == "rover" else tr.u
    e = np.asarray(tr.y[:-1] - tr.y_d[1:], dtype=float)
    d = Differentiator(dt, edot_filter_s)
    edot = np.fromiter((d(float(x)) for x in e), dtype=float, count=len(e))
    return e, edot, np.asarray(u[1:], dtype=float)


def reached_index(e: np.ndarray) -> int | None:
    """First sample where e is 0 or has the other sign than at the start (None: never)."""
    hit = np.flatnonzero(e * e[0] <= 0.0) if len(e) else np.array([], dtype=int)
    return int(hit[0]) if len(hit) else None


# -- fitting --------------------------------------------------------------------------------------
def _span(x: np.ndarray, name: str) -> tuple[float, float]:
    lo, hi = float(np.min(x)), float(np.max(x))
    if not hi > lo:
        raise ExtractError(f"the fitted samples' {name} does not vary ({show(lo)} throughout): "
                           f"no range to partition")
    return lo, hi


def _degrees(x: np.ndarray, centres: tuple[float, ...]) -> np.ndarray:
    return np.array([triangular_degrees(float(v), centres) for v in x], dtype=float)


def fit(e: np.ndarray, edot: np.ndarray, u: np.ndarray, n_e: int = DEFAULT_SUBSETS,
        n_edot: int = DEFAULT_SUBSETS, min_support_frac: float = DEFAULT_MIN_SUPPORT_FRAC,
        edot_filter_s: float = 0.0, provenance: dict | None = None) -> RuleBase:
    """The rule base of the samples ``(e, edot, u)`` (module docstring: the fit and the fill).

    Parameters
    ----------
    e, edot, u : numpy.ndarray
        Samples of the error (output units), its rate (units/s) and the control.
    n_e, n_edot : int
        Subsets of e and of edot, each 2..:data:`~rcsmflc.control.fuzzy.MAX_SUBSETS`.
    min_support_frac : float
        A rule with support below this fraction of the samples is filled, in [0, 1).
    """
    for name, n in (("n_e", n_e), ("n_edot", n_edot)):
        require(2 <= n <= MAX_SUBSETS, name, f"must be in [2, {MAX_SUBSETS}], got {show(n)}")
    require(0 <= min_support_frac < 1, "min_support", f"must be in [0, 1), got "
            f"{show(min_support_frac)}")
    if not len(e):
        raise ExtractError("no samples to fit")
    ce = Partition(*_span(e, "e"), n_e).centres
    cd = Partition(*_span(edot, "edot"), n_edot).centres
    me, md = _degrees(e, ce), _degrees(edot, cd)
    support = me.T @ md                      # sum_k mu_i(e_k) mu_j(edot_k)
    weighted = me.T @ (md * u[:, None])      # sum_k w_ij(k) u_k
    min_support = min_support_frac * len(e)
    known = support > min_support
    if not known.any():
        raise ExtractError(f"no rule has support above {show(min_support)}")
    table = np.where(known, weighted / np.where(known, support, 1.0), np.nan)
    filled = ~known
    while np.isnan(table).any():
        # one pass outward: a rule next to a known one takes its known neighbours' mean
        padded = np.pad(table, 1, constant_values=np.nan)
        nb = np.stack([padded[:-2, 1:-1], padded[2:, 1:-1], padded[1:-1, :-2], padded[1:-1, 2:]])
        count = np.sum(~np.isnan(nb), axis=0)
        fill = np.isnan(table) & (count > 0)
        table[fill] = np.nansum(nb, axis=0)[fill] / count[fill]
    return RuleBase(ce, cd, tuple(map(tuple, table.tolist())), tuple(map(tuple, support.tolist())),
                    tuple(map(tuple, filled.tolist())), edot_filter_s, min_support,
                    dict(provenance or {}))


def extract(result, n_e: int = DEFAULT_SUBSETS, n_edot: int = DEFAULT_SUBSETS,
            fit_from: Literal["reached", "all"] = "reached",
            min_support_frac: float = DEFAULT_MIN_SUPPORT_FRAC, edot_filter_s: float = 0.0,
            overrides: list[str] | tuple[str, ...] = ()) -> RuleBase:
    """The rule base of a finished run (:class:`rcsmflc.runs.runner.RunResult`)."""
    e, edot, u = run_samples(result, edot_filter_s)
    finite = np.isfinite(e) & np.isfinite(edot) & np.isfinite(u)  # a held NaN reading
    e, edot, u = e[finite], edot[finite], u[finite]
    start = 0
    if fit_from == "reached":
        start = reached_index(e)
        if start is None:
            raise ExtractError("the error never crossed zero in this run (it never reached the "
                               "set-point): nothing to fit with --fit reached (--fit all fits "
                               "every sample)")
    s = result.summary
    prov = {"scenario": s["scenario"], "plant": s["plant"], "controller": s["controller"],
            "seed": s["seed"], "overrides": list(overrides),
            "u": ("F_RC, the hybrid's adaptive term (N)" if s["plant"] == "rover"
                  else "the controller's output"),
            "fit": fit_from, "first_sample": start + 1, "samples_fitted": len(e) - start,
            "converged": bool(s["converged"])}
    if s.get("robot"):
        prov["robot"] = s["robot"]
    return fit(e[start:], edot[start:], u[start:], n_e, n_edot, min_support_frac, edot_filter_s,
               prov)


# -- the file -----------------------------------------------------------------------------------
def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v) if isinstance(v, int) or math.isfinite(v) else "nan"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _rows(name: str, rows) -> list[str]:
    return [f"{name} = ["] + [f"  {_toml_value(list(r))}," for r in rows] + ["]"]


def to_toml(rb: RuleBase) -> str:
    """The rules file: a header saying how to read it, provenance, edot, partitions, rules."""
    n_e, n_d = len(rb.e_centres), len(rb.edot_centres)
    lines = [
        "# rcsmflc rule base (Tzafestas & Rigatos 1999, Section 5.3), written by `rcsmflc extract`.",
        "# Rules: IF e = E_i AND edot = Edot_j THEN u = consequents[i][j] (Sugeno, singletons);",
        "# row i: the i-th centre of partitions.e, column j: the j-th of partitions.edot.",
        "# Triangular subsets peaked at the centres (the outer ones shoulders), product",
        "# inference, centre of gravity (eq. 45). e = y - y_d; edot: see [edot].",
        "# consequents[i][j] = sum_k w u_k / sum_k w, w = mu_i(e_k) mu_j(edot_k), over the fitted",
        "# samples (weighted least squares); support[i][j] = sum_k w (sample-equivalents).",
        f"# Little support: support < rules.min_support = {show(rb.min_support)} (a fraction of the",
        "# samples fitted); such a rule is filled with the mean of its 4-neighbours (passes",
        f"# outward from the data) and marked true in rules.filled: {rb.filled_count} of "
        f"{n_e * n_d} here.",
        "# Drive with it: rcsmflc run SCENARIO --controller rulebase "
        "--set controller.rulebase.file=THIS.toml",
        f"format = {FORMAT}",
        "",
        "[provenance]",
    ]
    lines += [f"{k} = {_toml_value(v)}" for k, v in rb.provenance.items()]
    lines += ["", "[edot]", f"definition = {_toml_value(EDOT_DEFINITION)}",
              f"filter_s = {_toml_value(float(rb.edot_filter_s))}", "",
              "[partitions]", f"e = {_toml_value(list(rb.e_centres))}",
              f"edot = {_toml_value(list(rb.edot_centres))}", "",
              "[rules]", f"min_support = {_toml_value(float(rb.min_support))}",
              f"filled_count = {rb.filled_count}"]
    lines += _rows("consequents", rb.table) + _rows("support", rb.support)
    lines += _rows("filled", rb.filled)
    return "\n".join(lines) + "\n"


def write(rb: RuleBase, path: str | Path) -> Path:
    """Write the rules file; a temporary file renamed into place, never a half-written one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{os.getpid()}.tmp"
    try:
        tmp.write_text(to_toml(rb), encoding="utf-8")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def _numbers(value, where: str) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{where}: expected a non-empty list of numbers, got {show(value)}")
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"{where}[{i}]: expected a number, got {show(v)}")
        if not math.isfinite(v):
            raise ConfigError(f"{where}[{i}]: must be finite, got {show(v)}")
        out.append(float(v))
    return tuple(out)


def _centres(parts: dict, key: str) -> tuple[float, ...]:
    where = f"partitions.{key}"
    if key not in parts:
        raise ConfigError(f"{where}: missing (the centres of the subsets of {key})")
    c = _numbers(parts[key], where)
    require(2 <= len(c) <= MAX_SUBSETS, where, f"must have 2 to {MAX_SUBSETS} centres, got "
            f"{len(c)}")
    for i in range(1, len(c)):
        require(c[i] > c[i - 1], where, f"must increase strictly: [{i - 1}] = {show(c[i - 1])}, "
                f"[{i}] = {show(c[i])}")
    return c


def _table(rules: dict, key: str, n_e: int, n_d: int, kind=float):
    where = f"rules.{key}"
    rows = rules.get(key)
    if not isinstance(rows, list) or len(rows) != n_e:
        got = f"{len(rows)} rows" if isinstance(rows, list) else show(rows)
        raise ConfigError(f"{where}: expected {n_e} rows (one per centre of partitions.e), "
                          f"got {got}")
    out = []
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != n_d:
            got = f"{len(row)} values" if isinstance(row, list) else show(row)
            raise ConfigError(f"{where}[{i}]: expected {n_d} values (one per centre of "
                              f"partitions.edot), got {got}")
        if kind is bool:
            for j, v in enumerate(row):
                if not isinstance(v, bool):
                    raise ConfigError(f"{where}[{i}][{j}]: expected true or false, got {show(v)}")
            out.append(tuple(row))
        else:
            out.append(_numbers(row, f"{where}[{i}]"))
    return tuple(out)


def parse(data: dict) -> RuleBase:
    """A :class:`RuleBase` from the rules file's TOML mapping (ConfigError naming the field)."""
    if data.get("format", FORMAT) != FORMAT:
        raise ConfigError(f"format: {show(data.get('format'))} is not allowed (allowed: {FORMAT})")
    for key in ("partitions", "rules"):
        if not isinstance(data.get(key), dict):
            raise ConfigError(f"[{key}]: missing table")
    ce, cd = _centres(data["partitions"], "e"), _centres(data["partitions"], "edot")
    rules = data["rules"]
    table = _table(rules, "consequents", len(ce), len(cd))
    support = _table(rules, "support", len(ce), len(cd)) if "support" in rules else ()
    filled = _table(rules, "filled", len(ce), len(cd), bool) if "filled" in rules else ()
    edot = data.get("edot", {})
    filter_s = _numbers([edot.get("filter_s", 0.0)], "edot.filter_s")[0] \
        if isinstance(edot, dict) else None
    require(filter_s is not None and filter_s >= 0, "edot.filter_s", "must be >= 0")
    min_support = _numbers([rules.get("min_support", 0.0)], "rules.min_support")[0]
    prov = data.get("provenance", {})
    return RuleBase(ce, cd, table, support, filled, filter_s, min_support,
                    dict(prov) if isinstance(prov, dict) else {})


def load(path: str | Path) -> RuleBase:
    """Read and check a rules file; ConfigError ``PATH: FIELD ...`` on bad input."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path} is not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path} is not valid TOML: {exc}") from None
    try:
        return parse(data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


# -- the controller -----------------------------------------------------------------------------
@dataclass
class RuleBaseParams:
    """``file``: the rules file (``rcsmflc extract``).  A scenario's loader has made it
    absolute (a path in a scenario file is relative to that file's folder, one on the command
    line to the working directory: :mod:`rcsmflc.runs.scenario`); a relative path given here
    directly is taken from the working directory."""

    file: str = ""

    def validate(self) -> None:
        require(bool(self.file), "file", "must name a rules file written by `rcsmflc extract` "
                "(--set controller.rulebase.file=PATH, or heading.rulebase.file for the heading "
                "loop)")
        try:
            load(self.file)  # a bad file is bad input, found before anything runs
        except ConfigError as exc:
            raise ConfigError(f"file: {exc}") from None


class RuleBaseController(Controller):
    """A static controller from a rules file: ``u = RB(e, edot)``, eq. (45), no memory.

    ``edot`` is the file's own definition (:class:`~rcsmflc.control.baselines.Differentiator` with its
    ``edot.filter_s``).  On the rover it is the hybrid's adaptive term F_RC.
    """

    name = "rulebase"
    Params = RuleBaseParams
    REQUIRED_EXAMPLE = {"file": str(EXAMPLE_RULES)}

    def __init__(self, params: RuleBaseParams, dt_s: float, u_min: float, u_max: float,
                 u_initial: float = 0.0) -> None:
        try:
            self.rules = load(params.file)
        except ConfigError as exc:
            raise ConfigError(f"controller.rulebase.file: {exc}") from None
        super().__init__(params, dt_s, u_min, u_max, u_initial)

    def reset(self) -> None:
        self._reset_common()
        self._d = Differentiator(self.dt_s, self.rules.edot_filter_s)

    def _update(self, y, y_d, yd_rate, saturation):
        e = y - y_d
        edot = self._d(e)
        if e != e or edot != edot:  # overflow of finite but absurd inputs: the base class holds
            return math.nan
        return self.rules.output(e, edot)
