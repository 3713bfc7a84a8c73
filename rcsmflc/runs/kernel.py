"""An optional compiled per-step kernel for the rover's stepping loop (numba, issue 26 point 3).

The rover's loop (:class:`rcsmflc.runs.rover_run.RoverLoop`) is pure Python, and its own
bytecode costs more per step than the goal allows over the physics.  With
``RCSMFLC_KERNEL=numba`` (and the extra ``pip install 'rcsmflc[numba]'``) the loop hands its
steps to a numba-compiled function, which calls MuJoCo's C ``mj_step`` itself.  The default,
``python``, is what the tests run; the kernel gives identical results (the same float
operations in the same order, no fastmath), checked by ``tools/golden.py --check`` under it
and by ``tests/runs/test_kernel.py``.

What the kernel computes itself: the hybrid speed loop (:class:`~rcsmflc.control.hybrid.Hybrid`
without its derivative term) around the robust RC-SMFLC's per-sample part (its sums and its
ramp), the heading loop at its rate (pure pursuit, its own hybrid and law), the plant's step
(the torque split and clip, the noise, the runaway and ``check_state`` checks) and the trace's
rows and pose samples.  What it leaves to Python:

* a law's event (or its answer watch): the law's own :meth:`RCSMFLC.update` is called from
  inside the kernel (numba's ``objmode``) with the law's per-sample state, and the inspection
  snapped where it acted, as the loop does.  Events are where the law's remedies live, one
  sample in twenty for each law on the rover; returning to the Python loop for each instead
  cost about 60 us an event (the call's packing and the Python step), measured: the kernel
  then saved 1.3 of the loop's 15 us a step;
* a whole step, taken by the Python loop (the kernel returns before computing anything of
  it): a refill of the noise block, the progress callback's step, a non-finite reading, a
  full row buffer (0.2 % of the rover scenarios' steps);
* a plant fault (a runaway speed, or what ``check_state`` finds): the kernel has stepped the
  physics, so it keeps the step's state and the loop raises the plant's own fault; and what
  a law's update raises (Ctrl-C lands there), raised by the loop after the steps before it.

Between two calls the Python objects hold the whole state: a call packs what it reads from
the laws, the hybrids and the plant into one float64 array, and unpacks what it wrote.  Any
other loop (another law, a derivative term, the Gymnasium environment's action) runs in
Python (:func:`eligible`).  numba is imported only when the kernel is asked for.
"""

from __future__ import annotations

import importlib.util
import math
import os
import threading

import numpy as np

from ..config import ConfigError
from ..control.heading import HeadingLoop
from ..control.hybrid import Hybrid
from ..control.rc_smflc import RCSMFLC
from ..plants import rover as rover_mod

#: the environment variable that selects the loop's stepping code
ENV = "RCSMFLC_KERNEL"
#: its values: the pure-Python loop (default), the numba kernel
MODES = ("python", "numba")

# -- the state array's slots (float64; the integers held exactly) -------------------------
K, STOP, Y, X, DELTA, HNEXT, PNEXT = 0, 1, 2, 3, 4, 5, 6
SU, SSUM, SSQ, SELAST, SLEFT, SDU = 7, 8, 9, 10, 11, 12          # the speed law
VF, SAT, FPD, FRC, FN = 13, 14, 15, 16, 17                        # the speed hybrid
PSTEPS, PTAU, PDELTA, PLIM, PCLIP, PNOISEI, PCHECK, YTRUE, NPOSE = (
    18, 19, 20, 21, 22, 23, 24, 25, 26)                            # the plant, the poses
RD, RVF, RSAT, RFPD, RFRC, RFN = 27, 28, 29, 30, 31, 32           # heading: r_d, its hybrid
HU, HSUM, HSQ, HELAST, HLEFT, HDU, HWATCH = 33, 34, 35, 36, 37, 38, 39  # heading's law
NSTATE = 40
NROWS, NH, NP, RUNV, REASON = 40, 41, 42, 43, 44                   # what a call wrote
SWATCH = 45  # the speed law's answer watch is on (its every step is the law's own)
NOUT = 46
#: the plant's warning counters as of its last check (``RoverPlant._warn_counts``)
WARN = 47
#: counts of the kernel's returns by reason (:data:`REASONS`), and of its steps, kept across
#: calls
COUNTS, NSTEPS = 52, 63
# constants, set once
(C_DT, C_RAMP, C_ARAMP, C_VTGT, C_XEND, C_PEVERY, C_HEVERY, C_HAS_H, C_BODIES, C_PROG,
 C_ALPHA, C_MKP, C_MEFF, C_UMIN, C_UMAX, C_INVL, C_RALPHA, C_RMKP, C_RMEFF, C_RUMIN,
 C_RUMAX, C_RON, C_TLIM, C_ADRV, C_ADRPOS, C_ROT, C_QD, C_NOISY, C_NBLOCK, C_CHECKN,
 C_PROGN, C_NB, C_HALFW, C_UPZ, C_FLIP, C_RUNAWAY) = range(64, 100)
SIZE = 100
#: why a kernel call returned: the step it stopped at is the Python loop's, but for a
#: runaway or a failed check (the kernel took that step: the loop raises the plant's fault)
#: and what a law's update raised (raised by the loop); ``internal`` is a bug, raised
REASONS = ("end", "buffer_full", "noise_refill", "progress", "non_finite", "runaway",
           "check_fault", "internal", "raised")
(R_END, R_FULL, R_NOISE, R_PROG, R_NONFIN, R_RUNAWAY, R_CHECKFAULT, R_INTERNAL,
 R_RAISED) = range(9)
#: counts of the laws' own updates called from the kernel (events, answer watch)
SCALLS, HCALLS = 61, 62
#: rows a call writes at most (the buffers' size)
CAPACITY = 4096


def mode() -> str:
    """The selected stepping code, from :data:`ENV` (ConfigError for an unknown value, or
    for ``numba`` without numba installed)."""
    value = os.environ.get(ENV, "python").strip() or "python"
    if value not in MODES:
        raise ConfigError(f"{ENV} = {value!r} is not a kernel (allowed: {', '.join(MODES)})")
    if value == "numba" and not available():
        raise ConfigError(f"{ENV} = 'numba' needs numba: pip install 'rcsmflc[numba]' "
                          f"(or unset {ENV} for the Python loop)")
    return value


def available() -> bool:
    """Whether numba is installed (it is not imported here)."""
    return importlib.util.find_spec("numba") is not None


def eligible(hyb, heading) -> bool:
    """Whether the kernel can take this loop's steps: the speed loop a
    :class:`~rcsmflc.control.hybrid.Hybrid` without its derivative term around a plain
    :class:`~rcsmflc.control.rc_smflc.RCSMFLC`, and no heading loop or one of the same law
    (the kernel replicates these, and only these; any other loop runs in Python)."""
    def plain(h) -> bool:
        return type(h) is Hybrid and not h.kd and type(h.adaptive) is RCSMFLC
    return plain(hyb) and (heading is None or (type(heading) is HeadingLoop
                                               and plain(heading.rate)))


_COMPILED = None


def _compiled():
    """The numba kernel and MuJoCo's ``mj_step`` address (numba imported and the kernel
    compiled, or loaded from numba's cache, on the first call)."""
    global _COMPILED, _call2, objmode, _law_event, _hybrid, _put
    if _COMPILED is None:
        import ctypes
        import glob

        from llvmlite import ir
        from numba import njit, objmode, types
        from numba.extending import intrinsic

        @intrinsic
        def call2(typingctx, fn, a, b):
            """``fn(a, b)`` for a C function ``void fn(void *, void *)`` at address ``fn``."""
            def codegen(context, builder, signature, args):
                ptr = ir.IntType(8).as_pointer()
                fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
                f = builder.inttoptr(args[0], fnty.as_pointer())
                builder.call(f, [builder.inttoptr(args[1], ptr), builder.inttoptr(args[2], ptr)])
                return context.get_dummy_value()
            return types.void(fn, a, b), codegen

        _call2 = call2
        _law_event = njit(cache=True)(_law_event_src)
        _hybrid = njit(cache=True)(_hybrid_src)
        _put = njit(cache=True)(_put_src)
        import mujoco
        here = os.path.dirname(mujoco.__file__)
        so = sorted(p for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
                    for p in glob.glob(os.path.join(here, pattern)))
        if not so:
            raise ConfigError(f"{ENV} = 'numba': MuJoCo's library is not in {here} (the "
                              f"kernel calls its mj_step); unset {ENV} for the Python loop")
        lib = ctypes.CDLL(so[0])
        address = ctypes.cast(lib.mj_step, ctypes.c_void_p).value
        # cache=True: the compiled code is kept in numba's cache (the mj_step address is an
        # argument, so nothing of this process is baked into it)
        _COMPILED = (njit(cache=True)(_steps), address)
    return _COMPILED


def _call2(fn, a, b):  # pragma: no cover - replaced by the intrinsic in _compiled
    raise RuntimeError("the kernel is not compiled")


objmode = None  # numba.objmode, bound in _compiled

#: the kernel whose call is running, per thread (the laws' updates reach it from the kernel)
_ACTIVE = threading.local()


def _law_update(which, index, y, y_d, sat, u, sum_, sq, e_last, left, du):
    """A law's own update (``which``: 0 the speed law at step ``index``, 1 the heading loop's
    at the kernel's ``index``-th heading sample of this call), called from inside the kernel
    with the law's per-sample state; returns its output and that state."""
    return _ACTIVE.kernel.law_update(which, index, y, y_d, sat, u, sum_, sq, e_last, left, du)


def _law_event_src(which, index, y, y_d, sat, u, sum_, sq, e_last, left, du):
    """:func:`_law_update` from compiled code (numba's objmode; compiled as ``_law_event``,
    a function of its own: an objmode block inside the kernel's loop made every plain step
    of it slower, by 1.5 us a step)."""
    with objmode(f_rc="float64", u2="float64", sum2="float64", sq2="float64",
                 e2="float64", left2="int64", du2="float64", watch="boolean"):
        f_rc, u2, sum2, sq2, e2, left2, du2, watch = _law_update(
            which, index, y, y_d, sat, u, sum_, sq, e_last, left, du)
    return f_rc, u2, sum2, sq2, e2, left2, du2, watch


def _hybrid_src(which, index, v, v_d, a_d, sat, v_f, u, sum_, sq, e_last, left, du, watch,
                alpha, m_kp, m_eff, u_min, u_max):
    """:meth:`Hybrid.update` (without its derivative term) around :meth:`RCSMFLC.update`:
    between events the law's sums and ramp here, at an event (or with its answer watch on)
    the law's own update (:func:`_law_update`).  Returns the force, the saturation, the
    hybrid's filtered speed, PD and adaptive parts, the law's per-sample state after it and
    whether the law's own update was called (compiled as ``_hybrid``)."""
    v_f = v if v_f != v_f else v_f + alpha * (v - v_f)
    f_pd = m_kp * (v_d - v_f)
    e = v - v_d
    called = left == 1 or watch
    if called:
        f_rc, u, sum_, sq, e, left, du, watch = _law_event(
            which, index, v, v_d, sat, u, sum_, sq, e_last, left, du)
    else:
        sum_ += e
        d = e - e_last
        if d == d:
            sq += d * d
        left -= 1
        if du != 0.0:  # the law's `if self._du`: NaN counts as set, as there
            u += du
        f_rc = u
    f = m_eff * a_d + f_pd + f_rc
    if f >= u_max:
        sat = 1
        f = u_max
    elif f <= u_min:
        sat = -1
        f = u_min
    else:
        sat = 0
    return f, sat, v_f, f_pd, f_rc, u, sum_, sq, e, left, du, watch, called


def _put_src(a, i, values):
    """Row ``i`` of ``a`` set to ``values``, a tuple of floats (compiled as ``_put``)."""
    for j in range(len(values)):
        a[i, j] = values[j]


_law_event = _hybrid = _put = None  # compiled in _compiled


def _steps(s, rows, hrows, pk, pose_a, body_pa, body_qa, p0, sens, ctrl, xmat, qvel, xpos,
           xquat, gxpos, warn, ix, noise, sides, fn, m_addr, d_addr):
    """The steps from ``s[K]`` until one is the Python loop's (compiled by numba).

    Each line replicates :meth:`Hybrid.update`, :meth:`RCSMFLC.update` (its per-sample part),
    :meth:`HeadingLoop.update`, :meth:`RoverPlant.step` (with :meth:`RoverPlant.check_state`)
    and the loop's own step operation by operation, in the same order.  Whatever hands a step
    to the Python loop is known at its start, before any of it is computed (a law's own
    update cannot be taken back); a fault found after the physics keeps the step's state.
    Poses go straight into
    the loop's sample arrays from row ``p0`` on; ``ix`` holds the warning counters' indices
    in ``warn`` and then the ground-touching geoms' y in ``gxpos``."""
    dt, ramp_s, a_ramp, v_target, x_end = s[C_DT], s[C_RAMP], s[C_ARAMP], s[C_VTGT], s[C_XEND]
    pose_every, h_every = int(s[C_PEVERY]), int(s[C_HEVERY])
    has_h, bodies, prog = s[C_HAS_H] != 0.0, s[C_BODIES] != 0.0, s[C_PROG] != 0.0
    alpha, m_kp, m_eff, u_min, u_max = s[C_ALPHA], s[C_MKP], s[C_MEFF], s[C_UMIN], s[C_UMAX]
    inv_l, r_alpha, r_mkp, r_meff = s[C_INVL], s[C_RALPHA], s[C_RMKP], s[C_RMEFF]
    r_umin, r_umax = s[C_RUMIN], s[C_RUMAX]
    r_over_n, t_lim = s[C_RON], s[C_TLIM]
    adr_v, adr_pos, b, qd = int(s[C_ADRV]), int(s[C_ADRPOS]), int(s[C_ROT]), int(s[C_QD])
    noisy, n_block, prog_n = s[C_NOISY] != 0.0, int(s[C_NBLOCK]), int(s[C_PROGN])
    check_n, half_w, up_z_i, flip_z = int(s[C_CHECKN]), s[C_HALFW], int(s[C_UPZ]), s[C_FLIP]
    runaway = s[C_RUNAWAY]
    nb = int(s[C_NB])
    nw = ctrl.shape[0]
    n_warn = ix[0]
    cap = min(rows.shape[0], (pose_a.shape[0] - p0 - 1) * pose_every)

    k, stop, y, x, delta = int(s[K]), int(s[STOP]), s[Y], s[X], s[DELTA]
    h_next, pose_next = int(s[HNEXT]), int(s[PNEXT])
    su, ssum, ssq, selast, sleft, sdu = s[SU], s[SSUM], s[SSQ], s[SELAST], int(s[SLEFT]), s[SDU]
    v_f, sat, f_pd_n, f_rc_n, f_n = s[VF], int(s[SAT]), s[FPD], s[FRC], s[FN]
    r_d, rv_f, rsat, rf_pd, rf_rc, rf_n = s[RD], s[RVF], int(s[RSAT]), s[RFPD], s[RFRC], s[RFN]
    hu, hsum, hsq, helast, hleft, hdu = s[HU], s[HSUM], s[HSQ], s[HELAST], int(s[HLEFT]), s[HDU]
    h_watch, s_watch = s[HWATCH] != 0.0, s[SWATCH] != 0.0
    steps, p_tau, p_delta, p_lim = int(s[PSTEPS]), s[PTAU], s[PDELTA], s[PLIM]
    clip, noise_i, check_at, y_true = int(s[PCLIP]), int(s[PNOISEI]), int(s[PCHECK]), s[YTRUE]
    npose = int(s[NPOSE])
    nr = nh = npo = 0
    reason = R_END
    run_v = 0.0
    lat = psi = r = 0.0  # the heading step's inputs (read where it acts)
    while k < stop and x < x_end:
        # -- what makes this step the Python loop's, known before any of it is computed ---
        if nr >= cap:
            reason = R_FULL
            break
        h_step = has_h and k == h_next
        if noisy and noise_i == n_block:
            reason = R_NOISE
            break
        p_step = k == pose_next
        if p_step and prog and (npose + 1) % prog_n == 0:
            reason = R_PROG
            break
        # every input of the step finite, so that nothing after a law's own update (which
        # cannot be taken back) can need the Python step
        if y - y != 0.0:
            reason = R_NONFIN
            break
        if h_step:
            lat = sens[adr_pos + 1]
            psi = math.atan2(xmat[b + 3], xmat[b])
            r = xmat[b + 6] * qvel[qd] + xmat[b + 7] * qvel[qd + 1] + xmat[b + 8] * qvel[qd + 2]
            if (lat - lat) + (psi - psi) + (r - r) != 0.0:
                reason = R_NONFIN
                break
        # -- the speed loop: Hybrid.update(y, v_d, a_d) around RCSMFLC.update ------------
        t = k * dt
        if t < ramp_s:
            v_d = a_ramp * t
            a_d = a_ramp
        else:
            v_d = v_target
            a_d = 0.0
        out = _hybrid(0, k, y, v_d, a_d, sat, v_f, su, ssum, ssq, selast, sleft, sdu, s_watch,
                      alpha, m_kp, m_eff, u_min, u_max)
        if out[9] < 0:  # the law's update raised (Ctrl-C): the step is not taken
            reason = R_RAISED
            break
        (u, sat, v_f, f_pd_n, f_rc_n, su, ssum, ssq, selast, sleft, sdu, s_watch, called) = out
        f_n = u
        s[SCALLS] += called
        # -- the heading loop at its rate: HeadingLoop.update, its Hybrid, its RCSMFLC ----
        if h_step:
            h_next += h_every
            psi_d = -math.atan(lat * inv_l)
            vv = y if y > 0.0 else 0.0
            r_d = 2.0 * vv * math.sin(psi_d - psi) * inv_l
            out = _hybrid(1, nh, r, r_d, 0.0, rsat, rv_f, hu, hsum, hsq, helast, hleft, hdu,
                          h_watch, r_alpha, r_mkp, r_meff, r_umin, r_umax)
            if out[9] < 0:
                reason = R_RAISED
                break
            (delta, rsat, rv_f, rf_pd, rf_rc, hu, hsum, hsq, helast, hleft, hdu, h_watch,
             called) = out
            rf_n = delta
            s[HCALLS] += called
            _put(hrows, nh, (r, r, delta, r_d, rf_pd, rf_rc, lat, psi, float(k)))
            nh += 1
        # -- the plant: RoverPlant.step(u, delta) -----------------------------------------
        tau = u * r_over_n
        if (tau - tau) + (delta - delta) != 0.0:
            # finite inputs give finite outputs, and a law's own update cannot be taken
            # back for the Python step to take this one again: never, and loud
            reason = R_INTERNAL
            break
        if delta != p_delta:
            p_delta = delta
            p_lim = t_lim - abs(delta) if delta != 0.0 else t_lim
        if tau > p_lim:
            tau = p_lim
            clip = 1
        elif tau < -p_lim:
            tau = -p_lim
            clip = -1
        else:
            clip = 0
        if delta != 0.0:
            right, left = tau + delta, tau - delta
            for i in range(nw):
                sd = sides[i]
                ctrl[i] = right if sd > 0.0 else (left if sd < 0.0 else tau)
        else:
            for i in range(nw):
                ctrl[i] = tau
        p_tau = tau
        _call2(fn, m_addr, d_addr)
        steps += 1
        v = sens[adr_v]
        if not abs(v) < runaway:  # also True for NaN: the plant raises its fault
            reason = R_RUNAWAY
            run_v = v
            break
        if steps == check_at:  # RoverPlant.check_state: the plant raises what it finds
            check_at = steps + check_n
            bad = False
            for j in range(n_warn):
                if warn[ix[1 + j]] != s[WARN + j]:
                    bad = True
            top = 0.0
            nan = False
            for j in range(2 + n_warn, ix.shape[0]):
                g = abs(gxpos[ix[j]])
                if g != g:
                    nan = True
                elif g > top:
                    top = g
            if (top > half_w and not nan) or xmat[up_z_i] < flip_z:
                bad = True
            if bad:
                reason = R_CHECKFAULT
                break
        y_true = v
        pos = sens[adr_pos]
        if noisy:
            v += noise[noise_i]
            noise_i += 1
        if clip != 0:
            sat = clip
        y, x = v, pos
        _put(rows, nr, (y, y_true, u, f_pd_n, f_rc_n, x))
        nr += 1
        if p_step:
            pose_next += pose_every
            pk[npo] = k
            q = p0 + npo
            for j in range(7):
                pose_a[q, j] = sens[adr_pos + j]
            if bodies:
                for i in range(nb):
                    for j in range(3):
                        body_pa[q, i, j] = xpos[i, j]
                    for j in range(4):
                        body_qa[q, i, j] = xquat[i, j]
            npo += 1
            npose += 1
        k += 1
    s[K], s[Y], s[X], s[DELTA], s[HNEXT], s[PNEXT] = k, y, x, delta, h_next, pose_next
    s[SU], s[SSUM], s[SSQ], s[SELAST], s[SLEFT], s[SDU] = su, ssum, ssq, selast, sleft, sdu
    s[VF], s[SAT], s[FPD], s[FRC], s[FN] = v_f, sat, f_pd_n, f_rc_n, f_n
    s[RD], s[RVF], s[RSAT], s[RFPD], s[RFRC], s[RFN] = r_d, rv_f, rsat, rf_pd, rf_rc, rf_n
    s[HU], s[HSUM], s[HSQ], s[HELAST], s[HLEFT], s[HDU] = hu, hsum, hsq, helast, hleft, hdu
    s[HWATCH], s[SWATCH] = h_watch, s_watch
    s[PSTEPS], s[PTAU], s[PDELTA], s[PLIM], s[PCLIP] = steps, p_tau, p_delta, p_lim, clip
    s[PNOISEI], s[PCHECK], s[YTRUE], s[NPOSE] = noise_i, check_at, y_true, npose
    s[NROWS], s[NH], s[NP], s[RUNV], s[REASON] = nr, nh, npo, run_v, reason
    s[COUNTS + reason] += 1.0
    s[NSTEPS] += nr
    return nr


class RoverKernel:
    """The kernel bound to one :class:`~rcsmflc.runs.rover_run.RoverLoop`: called from the
    loop's inner while with the loop's own state, it runs the steps it can from there and
    returns the state after them (the Python loop then takes the next step itself).

    Parameters
    ----------
    loop : RoverLoop
        The loop (its plant, hybrid, heading loop, recorders and pose samples).
    progress_every : int
        The loop's progress callback is called at every this many pose samples (its steps
        are the Python loop's); 0 for no callback.
    """

    def __init__(self, loop, progress_every: int) -> None:
        self._fn, self._fn_addr = _compiled()
        plant, hyb, heading = loop.plant, loop.hyb, loop.heading
        self.plant, self.hyb, self.heading = plant, hyb, heading
        self.law = hyb.adaptive
        self.h_law = heading.adaptive if heading is not None else None
        self.rate = rate = heading.rate if heading is not None else None
        self.rec, self.pose_k, self.snap = loop.rec, loop.pose_k, loop.rec.snap
        self.h_rec = loop.h_rec
        self.h_rows = loop.h_rec.rows if loop.h_rec is not None else None
        self.h_snap = loop.h_rec.snap if loop.h_rec is not None else None
        self.last_events = self.h_last = 0
        self._h_base = 0
        self.pose_p, self.body_p, self.body_q = loop.pose_p, loop.body_p, loop.body_q
        self.bodies = loop.bodies
        d = plant.data
        s = self.s = np.zeros(SIZE)
        # the plant's and the loop's constants: read here, never copied into the kernel's
        # code (its cache would keep a copy when the plant's changed)
        s[C_DT:C_RUNAWAY + 1] = (
            loop.dt_s, loop.ramp_s, loop.a_ramp, loop.v_target, loop.x_end, loop.pose_every,
            loop.h_every, heading is not None, loop.bodies, progress_every > 0,
            hyb._alpha_v, hyb._m_kp, hyb.m_eff_kg, hyb.u_min, hyb.u_max,
            heading.inv_lookahead if heading is not None else 0.0,
            rate._alpha_v if rate else 0.0, rate._m_kp if rate else 0.0,
            rate.m_eff_kg if rate else 0.0, rate.u_min if rate else 0.0,
            rate.u_max if rate else 0.0,
            plant._r_over_n, plant.torque_limit_nm, plant._adr_v, plant._adr_pos,
            plant._rot_index, plant._root_dof + 3, plant._noisy, rover_mod._NOISE_BLOCK,
            rover_mod._CHECK_EVERY, max(progress_every, 1), plant.model.nbody,
            plant.half_width_m, plant._up_z_index, rover_mod.FLIP_UP_Z,
            rover_mod.RUNAWAY_SPEED_MPS)
        self.rows = np.empty((CAPACITY, 6))
        self.hrows = np.empty((CAPACITY // max(1, loop.h_every) + 2, 9))
        self.pk = np.empty(CAPACITY // loop.pose_every + 2, dtype=np.int64)
        warn = [int(w) for w, _ in rover_mod._WARNINGS]
        self.views = (d.sensordata, d.ctrl, d.xmat.reshape(-1), d.qvel, d.xpos, d.xquat,
                      d.geom_xpos.reshape(-1), d.warning.number,
                      np.array([len(warn), *warn, len(plant._touching_y), *plant._touching_y],
                               dtype=np.int64))
        self.sides = np.asarray(plant.wheel_sides, dtype=float)
        self.addr = (self._fn_addr, plant.model._address, d._address)
        self._warn_counts = None
        self.run_v = 0.0
        self._raised = None

    def counts(self) -> dict[str, int]:
        """How often the kernel returned to Python, by reason (:data:`REASONS`), and the
        steps it took (``kernel_steps``)."""
        out = {r: int(self.s[COUNTS + i]) for i, r in enumerate(REASONS)}
        out["kernel_steps"] = int(self.s[NSTEPS])
        out["speed_law_updates"] = int(self.s[SCALLS])
        out["heading_law_updates"] = int(self.s[HCALLS])
        return out

    def law_update(self, which, index, y, y_d, sat, u, sum_, sq, e_last, left, du):
        """:func:`_law_update`: the law's state set, its update called as its hybrid calls
        it, its inspection snapped where it acted (as the loop does after the step: the speed
        law's at step ``index``, the heading loop's at the heading row the kernel is about to
        write).  What the update raises is kept for :meth:`fault` (``_left`` -1 tells the
        kernel): nothing may propagate through the compiled code."""
        law = self.h_law if which else self.law
        law.u, law._sum, law._sq, law._e_last, law._left, law._du = u, sum_, sq, e_last, left, du
        try:
            f_rc = law.update(y, y_d, 0.0, sat)
        except BaseException as exc:  # Ctrl-C or SIGTERM lands here: raised after the call
            self._raised = exc
            return 0.0, u, sum_, sq, e_last, -1, du, False
        if which and law.events != self.h_last:
            self.h_last = self.h_snap(self._h_base + index)
        elif not which and law.events != self.last_events:
            self.last_events = self.snap(index)
        return (f_rc, law.u, law._sum, law._sq, law._e_last, law._left, law._du,
                law._answer_watch is not None)

    def __call__(self, k, stop, y, x, delta, h_next, pose_next, last_events, h_last):
        """The kernel's steps from step ``k``: the loop's locals in, the same after them out,
        and first True unless the kernel's last step was stopped (then :meth:`fault` raises
        what stopped it)."""
        law, s, hyb, plant = self.law, self.s, self.hyb, self.plant
        obs = plant._obs
        self.last_events, self.h_last = last_events, h_last
        if plant._warn_counts is not self._warn_counts:
            self._warn_counts = plant._warn_counts
            s[WARN:WARN + len(plant._warn_counts)] = plant._warn_counts
        pose_p, body_p, body_q = self.pose_p, self.body_p, self.body_q
        p0 = pose_p.n
        h_law = self.h_law
        s[SWATCH] = law._answer_watch is not None
        s[:RD] = (
            k, stop, y, x, delta, h_next, pose_next, law.u, law._sum, law._sq,
            law._e_last, law._left, law._du, hyb._v_f, hyb.saturation, hyb.f_pd_n,
            hyb.f_rc_n, hyb.f_n, plant.steps, plant._tau, plant._delta, plant._lim,
            plant.speed_clipped, plant._noise_i, plant._check_at, obs.y_true, p0)
        if h_law is not None:
            heading, rate = self.heading, self.rate
            self._h_base = len(self.h_rows)
            s[RD:NSTATE] = (
                heading.r_d, rate._v_f, rate.saturation, rate.f_pd_n, rate.f_rc_n, rate.f_n,
                h_law.u, h_law._sum, h_law._sq, h_law._e_last, h_law._left, h_law._du,
                h_law._answer_watch is not None)
        sens, ctrl, xmat, qvel, xpos, xquat, gxpos, warn, ix = self.views
        _ACTIVE.kernel = self
        n = self._fn(s, self.rows, self.hrows, self.pk, pose_p._a, body_p._a, body_q._a, p0,
                     sens, ctrl, xmat, qvel, xpos, xquat, gxpos, warn, ix, plant._noise,
                     self.sides, *self.addr)
        v = s[:NOUT].tolist()
        reason = v[REASON]
        if reason == R_INTERNAL:
            raise RuntimeError(f"kernel: a non-finite value at step {int(v[K])} from finite "
                               f"inputs (set {ENV}=python)")
        fault = reason >= R_RUNAWAY
        if n or fault:
            (law.u, law._sum, law._sq, law._e_last, sleft, law._du, hyb._v_f, sat, hyb.f_pd_n,
             hyb.f_rc_n, hyb.f_n, steps, plant._tau, plant._delta, plant._lim, clip, noise_i,
             check_at) = v[SU:YTRUE]
            law._left, hyb.saturation = int(sleft), int(sat)
            plant.steps, plant.speed_clipped = int(steps), int(clip)
            plant._noise_i, plant._check_at = int(noise_i), int(check_at)
            nh = int(v[NH])
            if nh:
                (heading.r_d, rate._v_f, rsat, rate.f_pd_n, rate.f_rc_n, rate.f_n, h_law.u,
                 h_law._sum, h_law._sq, h_law._e_last, hleft, h_law._du) = v[RD:HWATCH]
                rate.saturation, h_law._left = int(rsat), int(hleft)
                self.h_rec.add_block(self.hrows[:nh])
            if n:
                obs.y, obs.y_true, obs.position_m = v[Y], v[YTRUE], v[X]
                self.rec.add_block(self.rows[:n])
                npo = int(v[NP])
                if npo:
                    self.pose_k.extend(self.pk[:npo].tolist())
                    pose_p.n = p0 + npo
                    if self.bodies:
                        body_p.n = body_q.n = p0 + npo
            if fault:
                self.run_v = v[RUNV] if reason == R_RUNAWAY else None
        return (not fault, int(v[K]), v[Y], v[X], v[DELTA], int(v[HNEXT]), int(v[PNEXT]),
                self.last_events, self.h_last)

    def fault(self) -> None:
        """Raise what stopped the kernel's last step: what a law's update raised (Ctrl-C),
        or the plant's fault as :meth:`~rcsmflc.plants.rover.RoverPlant.step` raises it
        after its physics, a runaway speed or what
        :meth:`~rcsmflc.plants.rover.RoverPlant.check_state` finds."""
        plant = self.plant
        if self._raised is not None:  # what a law's update raised, as the Python loop would
            exc, self._raised = self._raised, None
            raise exc
        if self.run_v is None:
            plant.check_state()
            raise RuntimeError("kernel: the plant's check found no fault the kernel found")
        plant._runaway(self.run_v)
