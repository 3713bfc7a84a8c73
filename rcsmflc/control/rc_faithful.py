"""The paper-faithful RC-SMFLC (``rcsmflc-faithful``): Section 4 and nothing else.

The paper leaves two things open, and each is a parameter here, so that every reading of
it can be run (docs/results.md, "The paper's own law, read fairly", compares them):

* how long an iteration lasts (``iteration_period_s``): one sample (default), or u held over
  several samples between iterations, as Sections 5.2 and 6.1 describe the iterations;
* where the operating points sit on the n segments (``operating_points``): their centres
  (default) or their ends.

Read per sample the law rails on real dynamics (SPEC §1.2); held for about two of the
plant's time constants, with the operating points on the segments' ends, the four rules and
the narrowing alone converge on the welding step, with a period chosen from the plant,
which is knowledge the paper says the law does not need.  No reading tracks a ramp: once
narrowed, the universe never widens.  :mod:`rcsmflc.control.rc_smflc` is the robust law
built on the same core (:mod:`rcsmflc.control.rc_core`).
"""

from __future__ import annotations

import math

from .rc_core import RCCore, next_mode
from .rc_params import RCParams


class FaithfulRCSMFLC(RCCore):
    """RC-SMFLC as Section 4 states it, one iteration per ``iteration_period_s``.

    At each iteration (every sample by default; u held in between) ``edot`` is the backward
    difference of e over one iteration; R1-R4 choose the direction and the rule base moves u
    by one subset (eq. 45); at every crossing of ``e = 0`` between two iterations the
    universe narrows to ``[u_{k-1}, u_k]`` (eq. 44: the last inputs in effect on either
    side).  The universe starts as the actuator range (or ``universe_lo/hi``); eq. (46): no
    model, start from ``u0``.
    """

    name = "rcsmflc-faithful"
    Params = RCParams

    def reset(self) -> None:
        self._reset_common(self.p.u0)
        self.mode = self.p.initial_mode
        self._set_universe(*self._initial_universe(self.u_max - self.u_min))
        self._e_prev = math.nan
        self._u_side = {1: self.u, -1: self.u}
        # A degenerate bracket (equal values) would make delta 0; keep a tiny floor.
        self._min_width = 1e-9 * (self.u_max - self.u_min)
        period = self.p.iteration_period_s
        self._iteration_samples = 1 if period is None else max(1, round(period / self.dt_s))
        self._left = 1  # the first sample is an iteration

    def _update(self, y: float, y_d: float, yd_rate: float, saturation: int) -> float:
        self._left -= 1
        if self._left:  # between two iterations the same u_k (Section 5.2)
            return self.u
        self._left = self._iteration_samples
        e = y - y_d
        e_prev = self._e_prev
        self._e_prev = e
        side = 1 if e > 0 else (-1 if e < 0 else 0)
        if e_prev != e_prev:  # first sample: no edot yet, act in the initial direction
            if side:
                self._u_side[side] = self.u
            return self._shift(self.mode)
        if e * e_prev < 0:  # sign(e_k e_{k+1}) < 0: crossing of the diagonal e = 0
            self._narrow(self._u_side[-side], self.u, 0.0, self._min_width)
        if side:
            self._u_side[side] = self.u
        edot = (e - e_prev) / (self._iteration_samples * self.dt_s)
        s = e * edot  # eq. (43)
        self.mode = next_mode(self.mode, (s > 0) - (s < 0))
        return self._shift(self.mode)
