"""The robust RC-SMFLC on real plants: its targets against the tuned PI, and each remedy matters.

Every run goes through :func:`rcsmflc.runs.runner.run`: the rover in MuJoCo, the welding model and
its variants as discrete LTI plants.  A remedy's test runs the shipped scenario with that one
remedy switched off and shows the figure it protects getting worse (``tools/ablation.py``
prints the whole table).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rcsmflc.control import rc_search, rc_setpoint
from rcsmflc.plants.welding import DEN, NUM
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run


def _summary(name: str, sets=(), controller: str = "rcsmflc", seed: int | None = None) -> dict:
    return run(scenarios.load(name, list(sets), controller, seed)).summary


def _graded(name: str, sets=(), controller: str = "rcsmflc", seed: int | None = None) -> list:
    return _summary(name, sets, controller, seed)["phases"][1:]


@pytest.fixture(scope="module")
def uphill() -> list[dict]:
    return _graded("rover-uphill")


# -- the targets against the tuned PI ----------------------------------------------------------
@pytest.mark.parametrize("scenario", ["rover-uphill", "rover-downhill"])
def test_every_grade_is_held_within_issue_12s_bounds_of_the_tuned_pi(scenario):
    """On each graded phase, against the critically damped PI on the same robot: IAE <= 3x,
    settling <= the PI's + 1 s, control TV <= 1.5x, final |e| <= 0.005 m/s (measured: IAE
    1.2-1.6x, TV 1.24-1.42x, settling within 0.4 s of the PI's, final <= 1.4e-4 m/s)."""
    rc, pi = _graded(scenario), _graded(scenario, controller="pid")
    for a, b in zip(rc, pi):
        assert a["iae"] <= 3.0 * b["iae"], a["name"]
        assert a["settling_time_s"] is not None
        assert a["settling_time_s"] <= b["settling_time_s"] + 1.0, a["name"]
        assert a["control_tv"] <= 1.5 * b["control_tv"], a["name"]
        assert a["final_abs_error"] <= 0.005, a["name"]


def test_welding_step_settles_within_3_s_at_a_lower_control_tv_than_the_pi():
    """welding-step: the law settles in <= 3 s (measured 1.3 s) with a control TV <= 1.5x the
    least-IAE PI's (measured 3.2 against 15.5 kW: the PI goes rail to rail)."""
    rc = _summary("welding-step")["phases"][0]
    pi = _summary("welding-step", controller="pid")["phases"][0]
    assert rc["settling_time_s"] is not None and rc["settling_time_s"] <= 3.0
    assert rc["control_tv"] <= 1.5 * pi["control_tv"]


@pytest.mark.parametrize("scenario", ["welding-ramp-up", "welding-ramp-down"])
def test_welding_ramps_end_within_1_percent_and_each_hold_settles(scenario):
    """Each phase of the welding ramps ends within 1 % of the 80 K/s span (measured 0.06 % at
    worst, on the ramp-up itself), and the hold after each ramp settles."""
    for p in _summary(scenario)["phases"]:
        assert p["final_abs_error"] <= 0.01 * 80.0, p["name"]
        if p["name"] == "hold":
            assert p["settling_time_s"] is not None


@pytest.mark.parametrize("scenario,ramp", [("welding-ramp-up", "ramp-up"),
                                           ("welding-ramp-down", "ramp-down")])
def test_the_learnt_drift_is_what_keeps_a_ramp_close(scenario, ramp):
    """A ramp in the set-point asks for a ramp in the input: with the drift learnt from the
    law's own moves (ramp_drift) each ramp ends within 0.2 % of the 80 K/s span (measured
    0.06 % up, 0.04 % down); searching for a fixed u* without it, beyond 0.4 % (1.15 %: the
    swing then stretches the events; 0.43 %)."""
    def final(sets):
        p = next(q for q in _summary(scenario, sets)["phases"] if q["name"] == ramp)
        return p["final_abs_error"] / 80.0

    assert final([]) <= 0.002
    assert final(["controller.ramp_drift=0"]) > 0.004


@pytest.mark.parametrize("scenario", ["welding-ramp-up", "welding-ramp-down"])
def test_the_ramps_lead_is_taken_back_when_the_set_point_stops(scenario):
    """Behind the plant's lag, tracking a ramp leaves u ahead of the input that holds the
    end point; taking that lead back at once when the ramp stops (ramp_takeback) keeps the
    hold's bump 30 % smaller (measured 0.98 / 0.68 K/s, against 1.39 / 0.97 left to the
    search) with about half its control TV (0.12 / 0.07 against 0.20 / 0.14 kW)."""
    def hold(sets):
        return _summary(scenario, sets)["phases"][-1]

    on, off = hold([]), hold(["controller.ramp_takeback=false"])
    assert on["name"] == "hold"
    assert on["max_abs_error"] < 0.8 * off["max_abs_error"]
    assert on["control_tv"] < 0.7 * off["control_tv"]




@pytest.mark.parametrize("scenario,ramp", [("welding-ramp-up", "ramp-up"),
                                           ("welding-ramp-down", "ramp-down")])
def test_a_ramp_from_rest_starts_with_a_small_step(scenario, ramp):
    """A ramp's error starts at 0 and asks for u to follow at its rate: with the first step a
    quarter of a step's (ramp_first_frac) the ramp's largest |e| stays below 2 K/s (measured
    1.14 up, 1.04 down); with the full first step the law overshoots it and rings beyond
    3 K/s (3.71, 8.07)."""
    def peak(sets):
        return next(q for q in _summary(scenario, sets)["phases"]
                    if q["name"] == ramp)["max_abs_error"]

    assert peak([]) < 2.0
    assert peak(["controller.ramp_first_frac=1"]) > 3.0

def test_a_plant_at_rest_on_its_set_point_is_left_alone():
    """welding-ramp-down starts the plant at rest at 80 K/s, its set-point: its first output
    reads 1e-14 above it (rounding), which is no information, so the preheat stays within
    1e-9 K/s (a move on it had rung the plant by 4.3 K/s)."""
    pre = _summary("welding-ramp-down")["phases"][0]
    assert pre["name"] == "preheat"
    assert pre["max_abs_error"] < 1e-9

# -- each remedy matters -----------------------------------------------------------------------
def test_interpolation_lowers_the_control_tv(uphill):
    """Spreading each event's step over its samples (interpolate) lowers each grade's control
    TV by over a quarter (measured 32.9 / 32.2 N against 51.5 / 52.7 N in steps)."""
    stepped = _graded("rover-uphill", ["controller.interpolate=false"])
    for a, b in zip(uphill, stepped):
        assert a["control_tv"] < 0.75 * b["control_tv"]


@pytest.mark.parametrize("override", ["controller.landing=0", "controller.expand_factor=1"])
def test_the_search_and_its_landing_are_what_make_a_grade_fast(uphill, override):
    """Without the exponential search (expand_factor = 1) or without the secant landing
    (landing = 0: each progressing step shrinks) each grade's IAE is over 10x the default's
    (measured 0.67-1.6 against 0.024 m)."""
    off = _graded("rover-uphill", [override])
    for a, b in zip(uphill, off):
        assert b["iae"] > 10.0 * a["iae"]


def test_narrowing_keeps_the_law_from_chattering(uphill):
    """With the narrowed bracket 21x as wide (bracket_margin = 10: no narrowing to speak of)
    the force chatters: each grade's control TV is over 10x the default's (measured 32,100
    and 32,900 N against 29 and 29)."""
    off = _graded("rover-uphill", ["controller.bracket_margin=10"])
    for a, b in zip(uphill, off):
        assert b["control_tv"] > 10.0 * a["control_tv"]


def test_events_keep_the_law_from_chattering(uphill):
    """With an event at every physics step (no time-scale separation) the force chatters:
    the grades' summed control TV is over 10x the default's (measured 2,986 N against 58).
    Per grade it is 2,805 against 29 on the 5 % grade but only 182 against 29 (6x) on the
    10 % grade, where the one-step law finds its bracket again: the sum is the claim."""
    off = _graded("rover-uphill", ["controller.event_period_s=0.002"])
    assert sum(b["control_tv"] for b in off) > 10.0 * sum(a["control_tv"] for a in uphill)


def test_a_new_disturbance_ends_the_wait_for_the_last_crossings_lag(monkeypatch):
    """The lag-refractory wait ends when the error outgrows twice the last excursion (or the
    noise): on rover-sideslope, where the heading loop's small torque changes leave the speed
    law settled on tiny excursions, the +10 % grade's IAE without that rule is over twice the
    default's (measured 0.160 against 0.042 m)."""
    on = _summary("rover-sideslope", [], "rcsmflc", None)["phases"][1]
    monkeypatch.setattr(rc_search, "NEW_EXCURSION_RATIO", math.inf)
    off = _summary("rover-sideslope", [], "rcsmflc", None)["phases"][1]
    assert on["name"] == "uphill-10%"
    assert off["iae"] > 2.0 * on["iae"]


def test_the_floor_of_delta_sets_the_settled_dither(uphill):
    """The settled law dithers by its floor of delta: a floor 100x higher (1e-4 of the range)
    raises each grade's control TV by over 40 % (measured 55.5 / 57.8 N against 32.9 / 32.2)."""
    coarse = _graded("rover-uphill", ["controller.min_delta_frac=1e-4"])
    for a, b in zip(uphill, coarse):
        assert b["control_tv"] > 1.4 * a["control_tv"]


def test_the_noise_threshold_keeps_noisy_grades_within_0_03():
    """With sigma = 0.02 m/s speed noise (seed 0) every grade ends within 0.03 m/s (measured
    0.007 at worst); counting every prediction however small (noise_sigmas = 0) a grade ends
    0.035 m/s off."""
    noisy = ["noise.velocity_std=0.02"]
    assert max(p["final_abs_error"] for p in _graded("rover-uphill", noisy, seed=0)) <= 0.03
    off = _graded("rover-uphill", noisy + ["controller.noise_sigmas=0"], seed=0)
    assert max(p["final_abs_error"] for p in off) > 0.03


def test_the_lead_of_sigma_is_what_settles_a_lagging_plant():
    """Judged on the present error (lead_s = 0 and no lead from the measured or the fitted
    lag: the paper's e = 0 crossings) the welding step limit-cycles: it settles only in
    5.4 s, once the event period has stretched, with an IAE 9x the default's (158 against
    17.2), and never with the events held at 40 ms; on sigma = e + H edot it settles in
    1.4 s.  (The lag fitted on the step, hold_lag_id, alone gives it a lead that settles it
    in 2.35 s.)"""
    default = _summary("welding-step")["phases"][0]
    no_lead = ["controller.lead_s=0", "controller.lag_lead=false",
               "controller.hold_lag_id=false"]
    lagging = _summary("welding-step", no_lead)["phases"][0]
    assert default["settling_time_s"] is not None and default["settling_time_s"] <= 3.0
    assert lagging["settling_time_s"] is None or lagging["settling_time_s"] > 5.0
    assert lagging["iae"] > 5.0 * default["iae"]
    assert not _summary("welding-step", no_lead + ["controller.stretch_events=0"])["converged"]


STEP = '[{ name = "step", duration_s = 15.0, start = 50.0, end = 50.0 }]'
RAMP = ('[{ name = "ramp", duration_s = 10.0, start = 0.0, end = 80.0 }, '
        '{ name = "hold", duration_s = 5.0, end = 80.0 }]')
#: welding-ramp-down's set-points: 10 s at rest on 80 K/s, 80 -> 20 K/s in 10 s, 5 s hold
RAMP_DOWN = ('[{ name = "preheat", duration_s = 10.0, start = 80.0, end = 80.0 }, '
             '{ name = "ramp-down", duration_s = 10.0, start = 80.0, end = 20.0 }, '
             '{ name = "hold", duration_s = 5.0, end = 20.0 }]')


def _welding_variant(tmp_path, name: str, num, den, phases: str = STEP,
                     y0: float = 0.0, u_max: float = 10.0) -> str:
    """welding-step's step (or welding-ramp-up's ramp and hold: ``RAMP``; ``RAMP_DOWN``,
    from rest at ``y0`` = 80) on the welding model with other coefficients (an lti
    scenario)."""
    path = tmp_path / f"{name}.toml"
    path.write_text(
        f'plant = "lti"\nphases = {phases}\n'
        f"[lti]\nsample_period_s = 0.01\nu_min = 0.0\nu_max = {u_max!r}\ny0 = {y0!r}\n"
        f"num = {list(num)!r}\nden = {list(den)!r}\n"
        '[controller]\nname = "rcsmflc"\n[metrics]\nband_rel = 0.02\n')
    return str(path)


def _delayed_welding(tmp_path, samples: int, phases: str = STEP) -> str:
    """The welding model behind a dead time of ``samples`` samples."""
    return _welding_variant(tmp_path, f"delay{samples}", [0.0] * samples + list(NUM), DEN,
                            phases)


def test_the_lag_refractory_period_settles_a_plant_with_dead_time(tmp_path):
    """The welding model with a dead time of 3 samples (30 ms), the answer time not timed
    (answer_stretch = false): waiting after a crossing for the plant's measured lag before
    widening the search settles it (3.1 s); widening at once (lag_refractory = false)
    limit-cycles."""
    path = _delayed_welding(tmp_path, 3)
    # neither the answer time nor the fitted lag (hold_lag_id, which settles it too)
    untimed = ["controller.answer_stretch=false", "controller.hold_lag_id=false"]
    assert _summary(path, untimed)["converged"]
    assert not _summary(path, untimed + ["controller.lag_refractory=false"])["converged"]


def test_events_stretched_to_the_measured_lag_settle_a_long_dead_time(tmp_path):
    """The welding model behind 10 samples (100 ms) of dead time, with the answer time not
    timed (answer_stretch = false), limit-cycles on 40 ms events; once the lags measured span
    5 events and the excursions do not decay, the event period doubles and the loop settles
    (in 7.2 s); never stretching (stretch_events = 0) it cycles to the end."""
    path = _delayed_welding(tmp_path, 10)
    untimed = ["controller.answer_stretch=false"]
    assert _summary(path, untimed)["converged"]
    assert not _summary(path, untimed + ["controller.stretch_events=0"])["converged"]


def test_events_set_from_the_answer_time_settle_a_dead_time_at_once(tmp_path):
    """Behind 10 samples of dead time the first move is answered 11 samples later: the law
    makes no second move until then, the event period doubles twice to be longer than that
    (160 ms) and the lead takes the 100 ms, and the step settles in 2.8 s with IAE 57 and
    control TV 1.7; searching through the dead time on 40 ms events instead
    (answer_stretch = false) it limit-cycles for seconds (6.5 s, IAE 286, TV 48).  On
    welding-ramp-up's ramp the timed period ends the ramp 0.06 % of its span behind, against
    3.0 %."""
    step = _delayed_welding(tmp_path, 10)
    off = ["controller.answer_stretch=false"]
    on_s, off_s = _summary(step)["phases"][0], _summary(step, off)["phases"][0]
    assert on_s["settling_time_s"] is not None and on_s["settling_time_s"] < 4.0
    assert off_s["settling_time_s"] > 6.0
    assert off_s["iae"] > 4.0 * on_s["iae"] and off_s["control_tv"] > 10.0 * on_s["control_tv"]
    ramp = _delayed_welding(tmp_path, 10, RAMP)

    def behind(sets):
        return next(q for q in _summary(ramp, sets)["phases"]
                    if q["name"] == "ramp")["final_abs_error"] / 80.0

    assert behind([]) <= 0.01 < behind(off)


def test_the_drift_keeps_its_time_constant_when_events_cover_a_dead_time(tmp_path, monkeypatch):
    """Events stretched 4x for a 10-sample dead time make the ramp drift's weight per event
    4x (its time constant stays 2 s): the ramp ends 0.06 % of its span behind; with the
    weight per event kept (ramp_drift's 0.02), the drift learns 4x slower in time and the
    ramp ends 0.69 % behind, 12x more."""
    ramp = _delayed_welding(tmp_path, 10, RAMP)

    def behind():
        return next(q for q in _summary(ramp)["phases"]
                    if q["name"] == "ramp")["final_abs_error"] / 80.0

    on = behind()
    monkeypatch.setattr(rc_setpoint, "DRIFT_KEEPS_SECONDS", False)
    assert on <= 0.005 and behind() > 3.0 * on


def test_the_answer_time_is_not_timed_under_noise():
    """Any change beyond rounding is the answer, so a noisy output answers the first move
    at its first sample and nothing is stretched: the noisy runs are those of
    answer_stretch = false, sample for sample (a threshold at the noise had timed the
    signal-to-noise ratio instead of the plant: sigma 2 K/s on welding-ramp-up gave 40
    samples and a 16x period); noise-free, the nominal plant answers at once too."""
    for name, sets in (("welding-step", ["welding.noise_std=2.0"]),
                       ("welding-ramp-up", ["welding.noise_std=2.0"]),
                       ("welding-step", [])):
        on = run(scenarios.load(name, sets, "rcsmflc", 3))
        off = run(scenarios.load(name, sets + ["controller.answer_stretch=false"],
                                 "rcsmflc", 3))
        assert np.array_equal(on.trace.u, off.trace.u)



def test_stretched_events_let_a_ramp_be_tracked_through_a_dead_time(tmp_path):
    """The welding model behind 3 samples of dead time on welding-ramp-up's ramp, the answer
    time not timed (answer_stretch = false): chasing the ramp on 40 ms events the search's
    swing grows; the event period doubles once it does not shrink, and the ramp ends within
    1 % of its span (measured 0.37 %) and the hold settles; never stretching
    (stretch_events = 0) the ramp ends over 10 % behind (31 %)."""
    path = _delayed_welding(tmp_path, 3, RAMP)
    untimed = ["controller.answer_stretch=false"]

    def ramp(sets):
        s = _summary(path, untimed + sets)
        return s, next(q for q in s["phases"] if q["name"] == "ramp")["final_abs_error"] / 80.0

    s, final = ramp([])
    assert s["converged"] and final <= 0.01
    assert ramp(["controller.stretch_events=0"])[1] > 0.10


def test_a_decrease_near_the_actuator_limit_never_raises_the_input(tmp_path):
    """The welding model's numerator x30 with its slow pole at 0.99 (a DC gain of 3568
    (K/s)/kW, 120x nominal: the plant-robustness sweep's corner) needs 0.014 kW, 0.14 % of the
    torch; the first steps overshoot. The universe, fitted against the torch's lower
    limit, then leaves u below its lowest operating point, where the rule base's decrease
    points up: without the step toward the limit u climbed to 0.714 kW and stayed while y
    ran away to 2548 K/s (u rose 48 times with y over 100 K/s above the set-point); with it
    y peaks at 192 K/s and u never rises while y is that far above."""
    pole = 0.99
    num = [30.0 * c for c in NUM]
    path = _welding_variant(tmp_path, "hot", num, [1.0, -(pole + 0.63), pole * 0.63])
    tr = run(scenarios.load(path)).trace
    e = tr.y - tr.y_d
    assert tr.y.max() < 300.0
    assert not np.any((np.diff(tr.u) > 1e-9) & (e[1:] > 100.0))


def test_the_measured_lag_gives_a_slow_plant_the_lead_it_needs(tmp_path):
    """The welding model with its slow pole at 0.99 (a 1 s time constant, 8x the default
    lead): with the lead raised to the shortest lag measured after its crossings it settles;
    with the default lead alone (lag_lead = false) it does not within 15 s."""
    pole = 0.99
    num = [c * (1 - pole) / (1 - 0.96) for c in NUM]  # the same DC gain
    path = _welding_variant(tmp_path, "slow", num, [1.0, -(pole + 0.63), pole * 0.63])
    assert _summary(path)["converged"]
    # the lag fitted on the step (hold_lag_id) gives it a lead too: off here
    assert not _summary(path, ["controller.lag_lead=false",
                               "controller.hold_lag_id=false"])["converged"]


def test_the_lag_identified_on_a_ramp_settles_a_slow_plants_hold(tmp_path):
    """The welding model with its slow pole at 0.99 (a 1 s lag, 4x the lead of sigma) on
    welding-ramp-down's set-points: the fit of the period means over the ramp gives the lag
    (0.99 s), and the take-back and the hold's lead from it settle the hold (2.7 s,
    final |e| 0.06 K/s); with the lead's own estimate (ramp_lag_id = false) the take-back
    is a fifth of the lead the ramp built and the hold's search cycles with a 2.5 s period,
    not settled after 5 s (final |e| 0.67 K/s, band 0.4)."""
    pole = 0.99
    num = [c * (1 - pole) / (1 - 0.96) for c in NUM]  # the same DC gain
    path = _welding_variant(tmp_path, "slow-down", num, [1.0, -(pole + 0.63), pole * 0.63],
                            RAMP_DOWN, y0=80.0)

    def hold(sets):
        s = _summary(path, sets)
        return s, s["phases"][-1]

    on, on_hold = hold([])
    off, off_hold = hold(["controller.ramp_lag_id=false"])
    assert on_hold["name"] == "hold"
    assert on["converged"] and on_hold["settling_time_s"] is not None
    assert on_hold["final_abs_error"] < 0.2
    assert not off["converged"] and off_hold["settling_time_s"] is None


@pytest.mark.parametrize("gain, dead, settles_within_s", [(10.0, 0, 5.0), (0.5, 10, 12.0)])
def test_the_lag_identified_on_a_step_settles_a_slow_plant(tmp_path, gain, dead,
                                                           settles_within_s):
    """The welding model with its slow pole at 0.99 (a 1 s lag), two of the plant-robustness
    sweep's corners: 10x its numerator (DC gain 1,190 (K/s)/kW, u* 0.042 kW), and 0.5x
    behind a 10-sample (100 ms) dead time.  The fit of the period means over the step's
    search gives the lag (1.04 s; 1.17 s), and the lead from it (plus the dead time
    measured) settles the step (2.7 s, final |e| 0.004 K/s; 8.1 s, 0.06 K/s); with the lead
    from the lags measured after crossings alone (hold_lag_id = false) the search cycles
    around u*, not settled after 15 s (final |e| 5.3 K/s; 0.66 K/s and cycling)."""
    num = [0.0] * dead + [0.11 * gain, 0.22 * gain, 0.11 * gain]
    path = _welding_variant(tmp_path, f"slow-x{gain:g}-d{dead}", num, [1.0, -1.62, 0.6237])
    on = _summary(path)
    off = _summary(path, ["controller.hold_lag_id=false"])
    assert on["converged"] and on["phases"][0]["settling_time_s"] < settles_within_s
    assert on["phases"][0]["final_abs_error"] < 0.1
    assert not off["converged"]


def test_a_rate_read_over_a_span_of_a_long_lead_sees_through_noise(tmp_path):
    """The welding model with its slow pole at 0.99 (a 1 s lag) at gain x10, and at x30
    behind 3 samples, with 2 K/s of measurement noise (4 % of the step), seeds 0-3: the
    fitted lag makes sigma's lead 18-26 events, and sigma's one-event rate then carries 20x
    the noise of the mean error, so a standing error of several K/s reads as nothing.  Read
    again over an eighth of the lead's events (rate_span_frac) the rate settles the runs
    closer: IAE summed over the 8 runs 2,417 against 4,078 with it off (rate_span_frac = 0)."""
    def total(sets):
        iae = 0.0
        for gain, dead in ((10.0, 0), (30.0, 3)):
            num = [0.0] * dead + [0.11 * gain, 0.22 * gain, 0.11 * gain]
            path = _welding_variant(tmp_path, f"noisy-x{gain:g}-d{dead}", num,
                                    [1.0, -1.62, 0.6237])
            for seed in range(4):
                s = _summary(path, ["lti.noise_std=2.0"] + sets, seed=seed)
                iae += s["phases"][0]["iae"]
        return iae

    assert total([]) < 0.8 * total(["controller.rate_span_frac=0"])


def test_the_rovers_speed_is_never_fitted_as_a_lag(uphill):
    """On the rover the speed follows the PD loop and the grade, not the adaptive term: a
    fit of it on F_RC gives a lag of 0.7 s to minutes (u explains at most 45 % of what a
    fit without u leaves), which as a lead made rover-uphill's RMS error after 5 s 3.5x.
    The fit is believed only where u explains 90 % (LAG_ID_SHARE): rover-uphill is then the
    same with hold_lag_id off, sample for sample."""
    assert _graded("rover-uphill", ["controller.hold_lag_id=false"]) == uphill


def test_no_fixed_pi_tracks_the_low_gain_ramp_and_settles_the_high_gain_step(tmp_path):
    """The welding model with its gain x0.1 on welding-ramp-up's set-points (the torch
    widened to 3x the input the 50 K/s step needs, as in the family) and with its gain x30
    on welding-step's: behind one integrator
    a ramp lags by rate / (ki K), so the x0.1 plant (K = 2.97 (K/s)/kW) tracks the 8 K/s per
    s ramp within 1 % of its 80 K/s span only with ki >= 3.4, and the x30 plant settles its
    step only with ki far below that (0.316 at most on tools/against_pi.py's 41 x 41 grid).
    On a 7 x 13 log grid of (kp, ki) no PI does both; RC-SMFLC with its defaults does."""
    u_max = 3.0 * 50.0 / (0.1 * sum(NUM) / sum(DEN))  # 50.45 kW
    low = _welding_variant(tmp_path, "x0.1-ramp", [0.1 * c for c in NUM], DEN, RAMP,
                           u_max=u_max)
    high = _welding_variant(tmp_path, "x30-step", [30.0 * c for c in NUM], DEN)

    def both(controller: str, sets=()) -> tuple[bool, bool]:
        ramp = _summary(low, sets, controller)
        tracked = ramp["converged"] and ramp["phases"][0]["final_abs_error"] <= 0.01 * 80.0
        return tracked, _summary(high, sets, controller)["converged"]

    results = {(kp, ki): both("pid", [f"controller.pid.kp={kp!r}", f"controller.pid.ki={ki!r}",
                                      "controller.pid.kd=0", "controller.pid.tuning=manual"])
               for kp in np.logspace(-3, 0, 7).tolist() for ki in np.logspace(-3, 1, 13).tolist()}
    tracks = [ki for (_, ki), (t, _) in results.items() if t]
    settles = [ki for (_, ki), (_, c) in results.items() if c]
    assert tracks and settles  # each alone is possible
    assert min(tracks) > 3.0 and max(settles) < 0.5
    assert not any(t and c for t, c in results.values())
    assert both("rcsmflc") == (True, True)
