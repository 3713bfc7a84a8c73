"""Each baseline law of Sections 2, 3, 5.2 and 6.2.2 against its equations.

Every expected value below is computed by hand from the paper's equation, not by calling
the code under test; the docstring of each test names the fact and a figure that a wrong
law would change.  Conventions: ``e = y - y_d`` for the sliding-mode family (the package's),
``e = y_d - y`` for ILC (the paper's eqs. 47/48); controllers are built through
``rcsmflc.control.base.make`` and driven through ``update`` as the runner drives them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import lfilter

from rcsmflc.config import ConfigError
from rcsmflc.control import base as controllers
from rcsmflc.control.hybrid import Hybrid
from rcsmflc.plants.welding import DC_GAIN, DEN, NUM
from rcsmflc.runs import runner
from rcsmflc.runs import scenario as scenarios

WIDE = 1e9  # actuator limits far outside every output here: no clipping in the laws' tests
EPS = np.finfo(float).eps


def make(name: str, params: dict, dt: float = 0.1, lo: float = -WIDE, hi: float = WIDE):
    return controllers.make(name, params, dt, lo, hi)


def switching_term(name: str, params: dict, s: float) -> float:
    """The law's switching term at s: first-order law (s = e), G = b_hat = 1, no model, no
    set-point rate, so eq. (6)/(10)/(30) reduce to ``u = switching(s)``."""
    p = {"order": 1, "g_gain": 1.0, "b_hat": 1.0, **params}
    return make(name, p).update(s, 0.0)


# -- SMC, eqs. (6) and (20) -----------------------------------------------------------------
# Two samples 0.1 s apart: e goes 0.5 -> 0.6 (edot = 1.0), y 1.0 -> 1.2 (ydot = 2.0), the
# set-point rate 0.2 -> 0.4 (x_d'' = 2.0).
SECOND_ORDER = dict(order=2, lam=2.0, k_gain=3.0, g_gain=1.5, b_hat=4.0, f_a0=0.5, f_a1=0.25)
SAMPLES = [(1.0, 0.5, 0.2), (1.2, 0.6, 0.4)]


def second_sample_output(name: str, **extra) -> float:
    ctl = make(name, {**SECOND_ORDER, **extra})
    for y, y_d, rate in SAMPLES:
        u = ctl.update(y, y_d, rate, 0)
    return u


def test_smc_second_order_output_is_eq_20_by_hand():
    """Eq. (20) with sign(s): s = edot + lam e = 1.0 + 2*0.6 = 2.2 > 0, u_hat = x_d'' - lam
    edot = 0, f_hat = -0.5*1.2 - 0.25*2.0 = -1.1, so u = (1.1 + 1.5 (0 - 3 sign(s))) / 4 =
    -0.85 (a switching term of the wrong sign would give +1.4)."""
    assert second_sample_output("smc") == pytest.approx(-0.85, rel=1e-12)


def test_smc_first_order_output_is_eq_6_by_hand():
    """Eq. (6) with n = 1: s = e, u_hat = x_d' , u = (-f_hat + G (x_d' - K sign(e))) / b_hat.
    y = 2, y_d = 3 (s = -1), x_d' = 0.5, f_a0 = 0.5: u = (1.0 + 2 (0.5 + 4)) / 5 = 2.0
    (without the compensation -f_hat/b_hat it would be 1.8)."""
    ctl = make("smc", dict(order=1, k_gain=4.0, g_gain=2.0, b_hat=5.0, f_a0=0.5))
    assert ctl.update(2.0, 3.0, 0.5, 0) == pytest.approx(2.0, rel=1e-12)


def test_smc_switches_by_the_full_gain_across_s_equals_zero():
    """sign(s) is discontinuous: at s = +-1e-12 the outputs differ by 2 K = 6 exactly
    (SMC-BL's would differ by 2 K * 1e-12 / phi)."""
    p = {"k_gain": 3.0}
    gap = switching_term("smc", p, -1e-12) - switching_term("smc", p, 1e-12)
    assert gap == pytest.approx(6.0, rel=1e-12)


# -- SMC with boundary layer, eq. (10) with phi by eqs. (13)/(14) ---------------------------
def test_phi_by_the_balanced_condition_is_eq_14():
    """Eq. (14) with b = b_hat: phi = G K / lam = 1.5 * 3 / 2 = 2.25 (eq. 13 would give
    epsilon lam = 2.0 for epsilon = 1)."""
    assert make("smc-bl", SECOND_ORDER).phi == pytest.approx(2.25, rel=1e-15)


@pytest.mark.parametrize("order, phi", [(2, 0.6), (1, 0.3)])
def test_phi_by_the_accuracy_rule_is_eq_13(order, phi):
    """Eq. (13): phi = epsilon lam^(n-1): epsilon = 0.3, lam = 2 gives 0.6 for n = 2 and 0.3
    for n = 1 (the balanced rule would give G K / lam = 2.25)."""
    ctl = make("smc-bl", {**SECOND_ORDER, "order": order, "phi_rule": "accuracy",
                          "epsilon": 0.3})
    assert ctl.phi == pytest.approx(phi, rel=1e-15)


def test_smc_bl_inside_the_layer_is_linear_in_s():
    """Eq. (11), |s| < phi: s = 2.2 is inside the balanced layer phi = 2.25, so sat(s/phi)
    = 0.97778 and u = (1.1 + 1.5 (0 - 3 * 0.97778)) / 4 = -0.825 (SMC's sign(s) gives
    -0.85)."""
    expected = (1.1 + 1.5 * (0.0 - 3.0 * 2.2 / 2.25)) / 4.0
    assert expected == pytest.approx(-0.825, abs=1e-12)
    assert second_sample_output("smc-bl") == pytest.approx(expected, rel=1e-12)


def test_smc_bl_outside_the_layer_equals_smc():
    """Eq. (10), |s| > phi: sat saturates at sign(s). With the accuracy rule (phi = 0.2 for
    epsilon = 0.1, lam = 2) s = 2.2 is outside and u = -0.85, SMC's value to rounding."""
    u = second_sample_output("smc-bl", phi_rule="accuracy", epsilon=0.1)
    assert u == pytest.approx(-0.85, rel=1e-12)


# -- diagonal-type FLC, eq. (28) ------------------------------------------------------------
DIAGONAL = dict(order=1, lam=2.0, k_gain=5.0, e_max=1.0, edot_max=4.0, n_subsets=7)


def diagonal_term(e: float, edot: float, dt: float = 0.1) -> float:
    """The diagonal FLC's fuzzy term for (e, edot): two samples dt apart give edot; with
    order 1, G = b_hat = 1 and no set-point rate, u is the fuzzy term itself."""
    ctl = make("diagonal-flc", {**DIAGONAL, "g_gain": 1.0, "b_hat": 1.0}, dt)
    ctl.update(e - edot * dt, 0.0)
    return ctl.update(e, 0.0)


@pytest.mark.parametrize("e", [-0.9, -0.37, 0.0, 0.123, 0.5])
def test_diagonal_flc_is_zero_on_the_diagonal(e):
    """Property (c) of Section 3.4: on the diagonal s = lam e + edot = 0 the fuzzy term is 0
    (to 1e-12 K), so u is the equivalent control alone; at e = 0.5 a term of the wrong
    diagonal (lam e - edot = 0) would give about -K/3."""
    assert abs(diagonal_term(e, -DIAGONAL["lam"] * e)) <= 1e-12 * DIAGONAL["k_gain"]


def test_diagonal_flc_equivalent_control_on_the_diagonal():
    """On the diagonal the whole output is eq. (20)'s equivalent control: with G = 2,
    b_hat = 4, f_a0 = 1 and x_d' = 0.5 at y = 0.3, y_d = 0.1 (e = 0.2, edot = -0.4 on the
    diagonal of lam = 2): u = (0.3 + 2 * 0.5) / 4 = 0.325."""
    dt = 0.1
    ctl = make("diagonal-flc", {**DIAGONAL, "g_gain": 2.0, "b_hat": 4.0, "f_a0": 1.0}, dt)
    ctl.update(0.3 + 0.4 * dt, 0.1, 0.5)
    assert ctl.update(0.3, 0.1, 0.5) == pytest.approx(0.325, abs=1e-12)


@pytest.mark.parametrize("sign", [1, -1])
def test_diagonal_flc_saturates_at_k_far_from_the_diagonal(sign):
    """Condition 4 of eq. (28): far from the diagonal (e = 10 e_max, edot = 10 edot_max on
    the same side) |u_fuzz| = K = 5 exactly, and of sign -sign(s)."""
    assert diagonal_term(sign * 10.0, sign * 40.0) == pytest.approx(-sign * 5.0, rel=1e-12)


def test_diagonal_flc_grows_with_the_distance_from_the_diagonal():
    """Conditions (d)-(f) and 5 of eq. (28): along the normal to the diagonal through
    (0.1, -0.2), u_fuzz has the sign of -s and |u_fuzz| never decreases as |s| grows; it
    spans 0 to K (a law growing the other way would fail the order)."""
    lam = DIAGONAL["lam"]
    ts = np.linspace(-6.0, 6.0, 481)
    s = []
    u = []
    for t in ts:
        e, edot = 0.1 + lam * t, -0.2 + t  # (lam, 1) is the normal to lam e + edot = 0
        s.append(lam * e + edot)
        u.append(diagonal_term(e, edot))
    s, u = np.array(s), np.array(u)
    assert np.all(np.sign(u[np.abs(s) > 1e-9]) == -np.sign(s[np.abs(s) > 1e-9]))
    assert np.all(np.diff(u) <= 1e-12)  # non-increasing in s: |u| grows with |s| both ways
    assert u.max() == pytest.approx(5.0) and u.min() == pytest.approx(-5.0)


# -- SMFLC, eqs. (29), (30) and (38) ------------------------------------------------------------
SMFLC_P = dict(k_gain=3.0, lam=2.0)  # balanced phi = G K / lam = 1.5


def test_smflc_linear_characteristic_is_smc_bl():
    """Section 3.8 with equally spaced operating points: SMFLC's fuzzy term equals SMC-BL's
    -K sat(s/phi) to 2 ulp of K (4.4e-16 K) at 60,001 values of s over [-3 phi, 3 phi], for
    7, 2 and 100 subsets (the nonlinear default differs by up to 0.244 K)."""
    worst = 0.0
    for n in (7, 2, 100):
        p = {**SMFLC_P, "n_subsets": n, "order": 1, "g_gain": 1.0, "b_hat": 1.0}
        smflc = make("smflc", {**p, "characteristic": "linear"})
        smc_bl = make("smc-bl", p)
        for s in np.linspace(-3.0, 3.0, 60001) * smc_bl.phi:
            worst = max(worst, abs(smflc.update(s, 0.0) - smc_bl.update(s, 0.0)))
    assert worst <= 2 * EPS * SMFLC_P["k_gain"]


def test_smflc_default_is_the_nonlinear_characteristic_of_eq_38():
    """The default places the operating points at s_i = phi |c_i|^0.5 (c_i = 1/3, 2/3, 1):
    at s = phi/3, inside the first segment of gain (K/3)/(phi/sqrt 3), u_fuzz = -K/(3 sqrt 3)
    = -0.19245 K, where SMC-BL gives -K/3: they differ by 0.1409 K (0.4226 for K = 3).
    The largest difference, at the innermost point s_1 = phi/sqrt 3, is (1/sqrt 3 - 1/3) K
    = 0.244 K (0.732 for K = 3)."""
    phi = 1.5
    u = switching_term("smflc", SMFLC_P, phi / 3)
    bl = switching_term("smc-bl", SMFLC_P, phi / 3)
    assert u == pytest.approx(-3.0 / (3 * math.sqrt(3)), rel=1e-12)
    assert bl == pytest.approx(-1.0, rel=1e-12)
    assert abs(u - bl) == pytest.approx(0.42265, abs=1e-5)
    gap = max(abs(switching_term("smflc", SMFLC_P, s) - switching_term("smc-bl", SMFLC_P, s))
              for s in [*np.linspace(-2 * phi, 2 * phi, 2001), phi / math.sqrt(3)])
    assert gap == pytest.approx(3.0 * (1 / math.sqrt(3) - 1 / 3), rel=1e-9)


def segment_gains(params: dict) -> list[float]:
    """Gains k_i/phi_i of the characteristic's segments from s = 0 outwards (units of
    K/phi), measured from the controller's outputs at its operating points."""
    ctl = make("smflc", {**params, "order": 1, "g_gain": 1.0, "b_hat": 1.0})
    pts = [(s, u) for s, u in ctl.operating_points if s >= 0]
    for s, u in pts:  # the rule fired alone there: the output is its consequent
        assert switching_term("smflc", params, s) == pytest.approx(u, abs=1e-12)
    k, phi = params["k_gain"], ctl.phi
    return [-(u2 - u1) / (s2 - s1) * phi / k for (s1, u1), (s2, u2) in zip(pts, pts[1:])]


def test_smflc_default_gains_grow_with_s_as_eq_38_asks():
    """Eq. (38), k_1/phi_1 <= k_2/phi_2 <= k_3/phi_3: the default's segment gains are
    0.577, 1.394 and 1.817 K/phi (n = 7); the innermost is below the balanced gain K/phi
    (eq. 14) where the paper asks for it; SMC-BL's are 1, 1, 1."""
    gains = segment_gains(SMFLC_P)
    assert gains == pytest.approx([1 / math.sqrt(3),
                                   1 / 3 / (math.sqrt(2 / 3) - math.sqrt(1 / 3)),
                                   1 / 3 / (1 - math.sqrt(2 / 3))], rel=1e-9)
    assert gains == sorted(gains) and gains[0] < 1.0 < gains[-1]


def test_smflc_points_crowded_near_zero_break_eq_38():
    """spacing_exponent = 2 (Fig. 14, rule (b) of Section 3.8.2) puts the points at
    phi c_i^2: the gains fall with |s| (3, 1, 0.6 K/phi), the reverse of eq. (38)."""
    gains = segment_gains({**SMFLC_P, "spacing_exponent": 2.0})
    assert gains == pytest.approx([3.0, 1.0, 0.6], rel=1e-9)


def test_smflc_characteristic_is_odd_and_saturates_at_k():
    """Eq. (29), u_fuzz = -K_fuzz(|s|) sign(s): u(-s) = -u(s) at 201 points, and beyond
    phi (s = 1.01 phi, 10 phi) |u_fuzz| = K = 3 exactly."""
    for s in np.linspace(0.0, 3.0, 201):
        assert switching_term("smflc", SMFLC_P, -s) == pytest.approx(
            -switching_term("smflc", SMFLC_P, s), abs=1e-15)
    for s in (1.01 * 1.5, 15.0):
        assert switching_term("smflc", SMFLC_P, s) == -3.0


def test_smflc_output_is_eq_30_by_hand():
    """Eq. (30): u = b_hat^-1 (-f_hat + G (u_hat + u_fuzz)). With the samples of the SMC test
    s/phi = 2.2/2.25 = 0.97778 lies in the outer segment (0.8165 to 1, gain 1.8165 K/phi):
    u_fuzz = -K (2/3 + (0.97778 - 0.8165) 1.8165) = -2.879 and u = (1.1 + 1.5 * -2.879) / 4
    = -0.8046 (the linear characteristic gives SMC-BL's -0.825)."""
    z = 2.2 / 2.25
    c2 = math.sqrt(2 / 3)
    u_fuzz = -3.0 * (2 / 3 + (z - c2) * (1 / 3) / (1 - c2))
    expected = (1.1 + 1.5 * (0.0 + u_fuzz)) / 4.0
    assert expected == pytest.approx(-0.8046, abs=1e-4)
    assert second_sample_output("smflc") == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("key, value, allowed", [
    ("characteristic", "cubic", "'nonlinear', 'linear'"),
    ("spacing_exponent", 0.0, "(0, 10]"),
    ("spacing_exponent", 11.0, "(0, 10]"),
])
def test_smflc_bad_characteristic_is_one_line_naming_the_field(key, value, allowed):
    """A bad characteristic or spacing_exponent is a one-line ConfigError naming
    controller.smflc.<field> and the allowed values."""
    with pytest.raises(ConfigError) as err:
        controllers.make("smflc", {key: value}, 0.01, 0.0, 10.0, "controller.smflc")
    msg = str(err.value)
    assert "\n" not in msg and f"controller.smflc.{key}" in msg and allowed in msg


# -- ILC, eqs. (47) and (48) ------------------------------------------------------------------
def run_trial(ctl, ys, yds) -> list[float]:
    """One trial as the runner drives it: update (y of the previous step, y_d(t)) before the
    plant step; returns the inputs applied."""
    return [ctl.update(y, y_d, 0.0, 0) for y, y_d in zip(ys, yds)]


def test_ilc_one_trial_update_by_hand():
    """Eq. (48), e = y_d - y of the output each input produced (the y of the next call):
    y passed = [0, 1, 2.5, 3, 3.2], y_d = [2, 3, 3, 3, 3] gives e(t) = y_d(t) - y(t+1) =
    [1, 0.5, 0, -0.2], edot = [0, -5, -5, -2] /s (dt = 0.1); with g1 = 0.5, q1 = 0.1 the
    next inputs are [0.5, -0.25, -0.5, -0.3] and the last, unmeasured, input repeats the
    last correction, -0.3 (learning from the y passed with y_d(t), the output before u(t),
    would give [1, 1, -1.25, -0.5, -0.3])."""
    ctl = make("ilc", {"g1": 0.5, "q1": 0.1}, dt=0.1)
    assert run_trial(ctl, [0, 1, 2.5, 3, 3.2], [2, 3, 3, 3, 3]) == [0.0] * 5
    ctl.end_trial()
    u1 = run_trial(ctl, [0.0] * 5, [0.0] * 5)
    assert u1 == pytest.approx([0.5, -0.25, -0.5, -0.3, -0.3], abs=1e-12)


def test_ilc_relative_degree_shifts_the_error_by_r():
    """With relative_degree = 1 the input u(t) learns from y(t + 1), the y of call t + 2:
    the same trial gives e = [y_d(1) - 2.5, y_d(2) - 3, y_d(3) - 3.2] = [0.5, 0, -0.2] and
    g1 = 1 makes that the next inputs, the last two repeating -0.2."""
    ctl = make("ilc", {"g1": 1.0, "relative_degree": 1})
    run_trial(ctl, [0, 1, 2.5, 3, 3.2], [2, 3, 3, 3, 3])
    ctl.end_trial()
    assert run_trial(ctl, [0.0] * 5, [0.0] * 5) == pytest.approx([0.5, 0.0, -0.2, -0.2, -0.2])


def test_ilc_learned_input_is_clipped_to_the_limits():
    """The learned table stays within [u_min, u_max] = [0, 1]: g1 = 10 on e = [1, -1] gives
    10 and -10 unclipped."""
    ctl = make("ilc", {"g1": 10.0}, lo=0.0, hi=1.0)
    run_trial(ctl, [0.0, 1.0, 3.0], [2.0, 2.0, 2.0])
    ctl.end_trial()
    assert run_trial(ctl, [0.0] * 3, [0.0] * 3) == [1.0, 0.0, 0.0]


@pytest.mark.parametrize("value", [-1, 101])
def test_ilc_bad_relative_degree_is_one_line_naming_the_field(value):
    """relative_degree outside [0, 100] is a one-line ConfigError naming
    controller.ilc.relative_degree and the range."""
    with pytest.raises(ConfigError) as err:
        controllers.make("ilc", {"relative_degree": value}, 0.01, 0.0, 10.0, "controller.ilc")
    msg = str(err.value)
    assert "\n" not in msg and "controller.ilc.relative_degree" in msg and "[0, 100]" in msg


def markov(n: int) -> np.ndarray:
    """The welding plant's first n Markov parameters from its coefficients (h_0 = 0.11)."""
    impulse = np.zeros(n)
    impulse[0] = 1.0
    return lfilter(NUM, DEN, impulse)


def ilc_trial_errors(scenario: str, trials: int, overrides: list[str]) -> np.ndarray:
    """e = y_d - y and u of the last of ``trials`` trials of a real run (runner, welding
    plant)."""
    scn = scenarios.load(scenario, overrides + [f"controller.ilc.trials={trials}"],
                         controller="ilc")
    res = runner.run(scn)
    return res.trace.y_d - res.trace.y_true, res.trace.u


def test_ilc_deadbeat_gain_makes_one_more_sample_exact_per_trial():
    """Eq. (47) aligned with the first output u(t) moves: with g1 = 1/h_0 = 9.09 the
    contraction 1 - g1 h_0 of the lifted map's diagonal is 0, so after k learning updates
    the first k samples of the welding plant's output are exact (|e| < 1e-9, measured
    4e-11 at k = 8).  Learning from y(t - 1), which u(t) cannot move, adds the same
    correction to u(0) every trial: e(0) = -0.08 (k - 1) K/s (-0.56 at k = 8) and the later
    samples diverge (|e(5)| = 222 K/s at k = 8).  A 0 -> 0.8 K/s ramp over 10 samples from
    rest, limits +-1000 kW so that no input is clipped (the double zero of Gm at z = -1 makes
    the exact inputs alternate in sign)."""
    ov = [f"controller.ilc.g1={1 / NUM[0]!r}", "phases.0.duration_s=0.1",
          "phases.1.duration_s=0.05", "phases.0.end=0.8", "phases.1.end=0.8",
          "welding.u_min=-1000", "welding.u_max=1000"]
    for trials in (2, 4, 6, 9):
        e, _ = ilc_trial_errors("welding-ramp-up", trials, ov)
        assert np.abs(e[:trials - 1]).max() < 1e-9, trials
        assert abs(e[trials - 1]) > 1e-3  # the next sample is not learned yet


def test_ilc_trial_error_contracts_as_the_plant_predicts():
    """On welding-step (g1 = 0.01, 1,500 samples) each trial's error is the previous one's
    through the lifted map of eq. (47), e_{k+1} = (I - g1 H) e_k, H the Toeplitz matrix of
    Gm's Markov parameters (from NUM, DEN): to 1e-9 of max|e_k| at every sample but the last
    (whose input the trial cannot measure).  Hence: the first sample contracts by exactly
    1 - g1 h_0 = 0.9989, and the error norm shrinks every trial (ratios 0.709, 0.710, 0.713,
    0.719).  The first trial's error is a constant 50 K/s (u = 0), the next 50 (1 - g1 s(t)),
    s the monotone step response of Gm reaching its DC gain 29.73 within about 1 s of 15 s:
    so the first ratio lies in [|1 - g1 29.73|, 1.02 |1 - g1 29.73|] = [0.703, 0.717].  The
    old timing (u(t) learning from y(t - 1)) misses the lifted prediction from trial 3 on by
    1.3e-3 to 3.5e-3 of max|e| (0.066 K/s) and the first-sample ratio by 1.2e-6; its error
    norms are within 0.1 % of these, which is why the test checks the map, not the norms."""
    g1 = 0.01
    errs = [ilc_trial_errors("welding-step", k, [f"controller.ilc.g1={g1}"]) for k in range(1, 6)]
    h0 = markov(1)[0]
    assert h0 == pytest.approx(0.11)
    ratios = []
    for (e0, _), (e1, u1) in zip(errs, errs[1:]):
        assert 0.0 < u1.min() and u1.max() < 10.0  # no input clipped: the map is linear
        e0, e1 = e0[:-1], e1[:-1]
        predicted = e0 - g1 * lfilter(NUM, DEN, e0)
        assert np.abs(e1 - predicted).max() <= 1e-9 * np.abs(e0).max()
        assert e1[0] / e0[0] == pytest.approx(1 - g1 * h0, abs=1e-12)
        ratios.append(np.linalg.norm(e1) / np.linalg.norm(e0))
    dc = abs(1 - g1 * DC_GAIN)
    assert all(r < 1 for r in ratios)
    assert dc <= ratios[0] <= 1.02 * dc


# -- the hybrid's force composition, eqs. (52)-(55) ------------------------------------------
M, IR, KP, DT = 40.0, 3.0, 10.0, 0.001  # m_eff = 43 kg


def hybrid(kd: float = 0.0, u0: float = 0.0, lo: float = -500.0, hi: float = 500.0) -> Hybrid:
    adaptive = controllers.make("none", {"u0": u0}, DT, lo, hi)
    return Hybrid(adaptive, M, IR, KP, kd, DT, lo, hi, derivative_filter_s=0.0)


def test_hybrid_force_is_feedforward_plus_p_plus_adaptive():
    """Eq. (52)/(55) velocity form with Kd = 0: F = m_eff a_d + m_eff Kp (v_d - v) + F_RC =
    43 * 0.5 + 43 * 10 * (4.2 - 4.0) + 0 = 107.5 N with a `none` adaptive term, 119.5 N with
    a constant F_RC = 12 N (a PD gain on m alone, 40 kg, would give 100.0 / 112.0)."""
    for u0, expected in ((0.0, 107.5), (12.0, 119.5)):
        h = hybrid(u0=u0)
        assert h.update(4.0, 4.2, 0.5) == pytest.approx(expected, rel=1e-12)
        assert h.f_pd_n == pytest.approx(86.0, rel=1e-12)
        assert h.f_rc_n == u0
        assert h.saturation == 0


def test_hybrid_kd_term_acts_on_the_error_rate():
    """Eq. (53)'s derivative part: F_PD = -m_eff (Kp e + Kd edot). The error goes -0.2 ->
    -0.19 in 1 ms (edot = 10 /s); Kd = 0.05: F_PD = -43 (10 * -0.19 + 0.05 * 10) = 60.2 N
    (Kp alone: 81.7 N)."""
    h = hybrid(kd=0.05)
    h.update(4.0, 4.2, 0.0)
    f = h.update(4.01, 4.2, 0.0)
    assert h.f_pd_n == pytest.approx(60.2, rel=1e-9)
    assert f == pytest.approx(60.2, rel=1e-9)


@pytest.mark.parametrize("v, flag, force", [(0.0, 1, 100.0), (8.4, -1, -100.0), (4.2, 0, 0.0)])
def test_hybrid_saturates_and_flags_it(v, flag, force):
    """Limits +-100 N: 43 * 10 * 4.2 = 1806 N is clipped to 100 with saturation = +1, -1806
    to -100 with -1, and no error gives 0 with 0 (the flag the adaptive law's anti-windup
    reads on its next update)."""
    h = hybrid(lo=-100.0, hi=100.0)
    assert h.update(v, 4.2, 0.0) == force
    assert h.saturation == flag
