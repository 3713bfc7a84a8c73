"""Every registered controller behind the one interface: bounded, finite outputs, the
non-finite measurement guard and the bumpless start from ``u_initial``.

``controller_name`` is parametrized over :func:`rcsmflc.control.base.names` (conftest), each
with its defaults and with the parameters the ``welding-step`` scenario gives it.
"""

from __future__ import annotations

import math

import pytest
from conftest import required_params
from hypothesis import given
from hypothesis import strategies as st

from rcsmflc.control import base as controllers
from rcsmflc.runs import laws
from rcsmflc.runs import scenario as scenarios

PARAM_SOURCES = ["defaults", "welding-step"]

REALISTIC = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
ANY_FINITE = st.floats(allow_nan=False, allow_infinity=False)
SATURATION = st.sampled_from([-1, 0, 1])
# 1 ms (robot), 20 ms (welding), 0.5 s (one robust-RC event per sample)
DT = st.sampled_from([0.001, 0.02, 0.5])
U_MIN = st.floats(min_value=-1e3, max_value=1e3)
U_WIDTH = st.floats(min_value=1e-3, max_value=1e3)
NONFINITE = st.sampled_from([math.nan, math.inf, -math.inf])


def params_for(name: str, source: str) -> dict:
    if source == "defaults":
        return required_params(name)
    return laws.params_of(scenarios.load(source), name) or required_params(name)


def build(name: str, source: str, dt: float, u_min: float, width: float):
    u_max = u_min + width
    if not u_max > u_min:
        u_max = u_min + 1.0
    return controllers.make(name, params_for(name, source), dt, u_min, u_max)


def samples(values, max_size=80):
    return st.lists(st.tuples(values, values, values, SATURATION), min_size=1,
                    max_size=max_size)


def check_bounded(ctl, seq):
    for k, (y, y_d, rate, sat) in enumerate(seq):
        u = ctl.update(y, y_d, rate, sat)
        assert math.isfinite(u), f"sample {k}: u = {u}"
        assert ctl.u_min <= u <= ctl.u_max, f"sample {k}: u = {u} outside limits"


@pytest.mark.parametrize("source", PARAM_SOURCES)
@given(seq=samples(REALISTIC), dt=DT, u_min=U_MIN, width=U_WIDTH)
def test_output_finite_and_within_limits_for_realistic_inputs(controller_name, source, seq,
                                                              dt, u_min, width):
    """For measurements, set-points and rates up to 1e6 in magnitude, every controller
    returns a finite u within [u_min, u_max] at every sample (no exception)."""
    check_bounded(build(controller_name, source, dt, u_min, width), seq)


@given(seq=samples(ANY_FINITE, max_size=30), dt=DT, u_min=U_MIN, width=U_WIDTH)
def test_output_finite_and_within_limits_for_arbitrary_finite_inputs(controller_name, seq,
                                                                     dt, u_min, width):
    """For arbitrary finite floats (up to +-1.8e308) as y, y_d, yd_rate, every controller
    returns a finite u within [u_min, u_max] at every sample (no exception)."""
    check_bounded(build(controller_name, "welding-step", dt, u_min, width), seq)


EXTREME = {
    # e = y - y_d overflows to inf although both are finite
    "error-overflow": [(1e308, -1e308, 0.0, 0)] * 3,
    # edot = (e_k - e_{k-1}) / dt overflows
    "rate-of-error-overflow": [(1e308, 0.0, 0.0, 0), (-1e308, 0.0, 0.0, 0)] * 2,
    # a huge (finite) set-point rate, differentiated by the SMC family
    "setpoint-rate": [(0.0, 0.0, 0.0, 0), (0.0, 0.0, 1.7e305, 0)],
    # a large but physical-looking error with a 1 ms sample
    "large-error": [(0.0, 0.0, 0.0, 0), (1e12, 0.0, 0.0, 0)],
}


@pytest.mark.parametrize("case", sorted(EXTREME))
def test_output_finite_and_within_limits_for_extreme_finite_inputs(controller_name, case):
    """Named extreme finite sequences (overflowing e, edot, or a huge set-point rate): every
    controller returns a finite u within [0, 10] at every sample (no exception)."""
    check_bounded(build(controller_name, "welding-step", 0.001, 0.0, 10.0), EXTREME[case])


@given(prefix=samples(REALISTIC), which=st.integers(0, 2), bad=NONFINITE, dt=DT)
def test_nonfinite_measurement_holds_the_output(controller_name, prefix, which, bad, dt):
    """A NaN/inf in y, y_d or yd_rate returns the held (previous) u and counts it in
    held_nonfinite; it never reaches the output."""
    ctl = build(controller_name, "welding-step", dt, 0.0, 10.0)
    for y, y_d, rate, sat in prefix:
        ctl.update(y, y_d, rate, sat)
    held = ctl.u
    before = ctl.held_nonfinite
    args = [1.0, 2.0, 0.0]
    args[which] = bad
    u = ctl.update(*args, 0)
    assert math.isfinite(u)
    assert u == held
    assert ctl.u == held
    assert ctl.held_nonfinite == before + 1


@given(seq=samples(REALISTIC),
       holes=st.lists(st.tuples(st.integers(0, 80), st.integers(0, 2), NONFINITE), max_size=10),
       dt=DT)
def test_nonfinite_measurement_does_not_reach_the_law_memory(controller_name, seq, holes, dt):
    """Interleaving NaN/inf samples leaves every later output identical to a twin controller
    that never saw them (the guard keeps them out of the law's state)."""
    clean = build(controller_name, "welding-step", dt, 0.0, 10.0)
    dirty = build(controller_name, "welding-step", dt, 0.0, 10.0)
    by_pos: dict[int, list] = {}
    for pos, which, bad in holes:
        by_pos.setdefault(min(pos, len(seq)), []).append((which, bad))
    for k, (y, y_d, rate, sat) in enumerate(seq):
        for which, bad in by_pos.get(k, []):
            args = [y, y_d, rate]
            args[which] = bad
            held = dirty.u
            assert dirty.update(*args, sat) == held
        assert dirty.update(y, y_d, rate, sat) == clean.update(y, y_d, rate, sat)
    assert dirty.held_nonfinite == sum(len(v) for k, v in by_pos.items() if k < len(seq))


def test_registry_lists_the_spec_controllers():
    """The registry holds the RC-SMFLC pair and the SPEC §1.3 baselines."""
    assert {"rcsmflc", "rcsmflc-faithful", "smc", "smc-bl", "diagonal-flc", "smflc", "ilc",
            "pid"} <= set(controllers.names())


def test_unknown_controller_is_a_config_error():
    """controller.make with an unknown name raises ConfigError naming controller.name."""
    with pytest.raises(controllers.ConfigError, match="controller.name"):
        controllers.make("nope", {}, 0.02, 0.0, 10.0)


def test_every_controller_exposes_the_inspection_attributes(controller_name):
    """Every controller has mode, delta, universe_lo/hi, events, crossings, held_nonfinite."""
    ctl = build(controller_name, "welding-step", 0.02, 0.0, 10.0)
    ctl.update(1.0, 2.0, 0.0, 0)
    for attr in ("mode", "delta", "universe_lo", "universe_hi", "events", "crossings",
                 "held_nonfinite"):
        assert hasattr(ctl, attr), attr


#: the laws with an initial output of their own, and the parameter that sets it
START_KEY = {"rcsmflc": "u0", "rcsmflc-faithful": "u0",
             "pid": "u_bias", "none": "u0", "ilc": "u0"}


def test_every_controller_starts_at_u_initial_clipped_to_the_limits(controller_name):
    """Before its first sample every controller's output (the value a non-finite first
    reading holds) is the u_initial it was built with: 3 within [0, 10], 10 for 20."""
    for u_initial, start in ((3.0, 3.0), (20.0, 10.0), (-5.0, 0.0)):
        ctl = controllers.make(controller_name, required_params(controller_name), 0.01, 0.0,
                               10.0, u_initial=u_initial)
        assert ctl.u == start
        assert ctl.update(math.nan, 5.0, 0.0, 0) == start


@pytest.mark.parametrize("name", sorted(START_KEY))
def test_a_law_at_the_set_point_starts_from_u_initial_unless_its_parameters_set_a_start(name):
    """Bumpless start: built with u_initial = 3 and given e = 0, a law's first output is 3
    within its first step (one subset, ``delta``, for the faithful RC law, which acts at
    every sample; exactly 3 for the others); its own u0 (PID: u_bias) = 1 overrides it."""
    ctl = controllers.make(name, {}, 0.01, 0.0, 10.0, u_initial=3.0)
    first_step = ctl.delta if name == "rcsmflc-faithful" else 0.0
    assert abs(ctl.update(5.0, 5.0, 0.0, 0) - 3.0) <= first_step * (1 + 1e-12)
    own = controllers.make(name, {START_KEY[name]: 1.0}, 0.01, 0.0, 10.0, u_initial=3.0)
    assert own.u == 1.0


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_a_non_finite_u_initial_is_refused_naming_it(bad):
    """A library caller's u_initial must be finite: ConfigError naming u_initial."""
    with pytest.raises(controllers.ConfigError, match="u_initial must be finite"):
        controllers.make("rcsmflc", {}, 0.01, 0.0, 10.0, u_initial=bad)
