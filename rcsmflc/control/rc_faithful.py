"""The paper-faithful RC-SMFLC (``rcsmflc-faithful``): Section 4 applied at every sample.

SPEC §1.2 lists how this fails on real dynamics; :mod:`rcsmflc.control.rc_smflc` is the
robust law built on the same core (:mod:`rcsmflc.control.rc_core`).
"""

from __future__ import annotations

import math

from .rc_core import RCCore, next_mode
from .rc_params import RCParams


class FaithfulRCSMFLC(RCCore):
    """RC-SMFLC exactly as Section 4 states it: one event per sample.

    ``edot`` is the backward difference of e over one sample; at every sample R1-R4 choose
    the direction and the rule base moves u by one subset; at every crossing of ``e = 0``
    the universe narrows to ``[u_{k-1}, u_k]`` (the last inputs in effect on either side).
    The universe starts as the actuator range (or ``universe_lo/hi``).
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

    def _update(self, y: float, y_d: float, yd_rate: float, saturation: int) -> float:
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
        edot = (e - e_prev) / self.dt_s
        s = e * edot  # eq. (43)
        self.mode = next_mode(self.mode, (s > 0) - (s < 0))
        return self._shift(self.mode)
