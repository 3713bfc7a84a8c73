"""The discrete linear plant (``plant = "lti"``, :mod:`rcsmflc.plants.lti`) and its scenarios.

The plant is checked against its difference equation and closed forms, the welding plant
as the lti plant with the paper's coefficients (issue 12, part 8's welding-plant test),
every refused ``[lti]`` input through the real command line (the ``cli`` fixture), the
shipped NS / HZ scenarios with the default controller, and a controller taking over the
plant at rest from its ``u_initial`` (the bumpless start).  Nothing is mocked.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rcsmflc.plants import lti
from rcsmflc.plants.base import PlantFault
from rcsmflc.plants.welding import DEN, NUM, WeldingPlant
from rcsmflc.runs import runner
from rcsmflc.runs import scenario as scenarios

RERUN = Path(sys.executable).parent / "rerun"
NS, HZ = "welding-ns-step", "welding-hz-step"
#: a line of an error message is short (as in test_scenario.py)


def plant(num, den, y0=0.0, u_min=-1e3, u_max=1e3, **kw) -> lti.LTIPlant:
    return lti.LTIPlant(num, den, 0.01, u_min, u_max, y0, **kw)


def outputs(p: lti.LTIPlant, inputs) -> np.ndarray:
    """The plant's true output after each input, from a reset at seed 0."""
    p.reset(0)
    return np.array([p.step(float(u)).y_true for u in inputs])


# -- the plant against its equations ----------------------------------------------------------
def test_welding_coefficients_reproduce_the_papers_difference_equation_sample_by_sample():
    """The lti plant with NUM = (0.11, 0.22, 0.11), DEN = (1, -1.59, 0.6048) is
    y_k = 1.59 y_{k-1} - 0.6048 y_{k-2} + 0.11 (u_k + 2 u_{k-1} + u_{k-2}) at each of 2000
    samples of random torch power in [0, 10] kW (agreement to 1e-12 relative; a swapped
    or mis-signed coefficient differs by more than 1 % within a few samples)."""
    assert NUM == (0.11, 0.22, 0.11) and DEN[0] == 1.0
    assert math.isclose(DEN[1], -1.59, abs_tol=1e-15) and math.isclose(DEN[2], 0.6048, abs_tol=1e-15)
    u = np.random.default_rng(7).uniform(0.0, 10.0, 2000)
    y = outputs(lti.LTIPlant(NUM, DEN, 0.01, 0.0, 10.0), u)
    ref, y1, y2, u1, u2 = [], 0.0, 0.0, 0.0, 0.0
    for uk in u:
        yk = 1.59 * y1 - 0.6048 * y2 + 0.11 * (uk + 2 * u1 + u2)
        ref.append(yk)
        y1, y2, u1, u2 = yk, y1, uk, u1
    np.testing.assert_allclose(y, ref, rtol=1e-12, atol=1e-12)
    # the welding plant is this plant under its own name, output for output
    np.testing.assert_array_equal(outputs(WeldingPlant(0.01, 0.0, 10.0), u), y)


def test_welding_plant_step_response_settles_to_its_dc_gain_29_73():
    """A 1 kW step from rest settles to the DC gain 0.44 / 0.0148 = 29.73 K/s (within 1e-6
    after 2000 samples, the slow pole 0.96 decaying as 0.96^k); the attribute says so too."""
    p = WeldingPlant(0.01, 0.0, 10.0)
    y = outputs(p, np.ones(2000))
    assert p.dc_gain == pytest.approx(29.7297, abs=1e-4)
    assert y[-1] == pytest.approx(0.44 / 0.0148, abs=1e-6)
    assert y[0] == pytest.approx(0.11)  # b_0: the direct feedthrough of the first sample


def test_a_first_order_step_response_is_its_closed_form():
    """G = 0.2 / (1 - 0.8 z^-1): the unit step response from rest is y_k = 1 - 0.8^k
    (k = 1, 2, ... samples after the step), to 1e-12 over 200 samples."""
    y = outputs(plant([0.2], [1.0, -0.8]), np.ones(200))
    k = np.arange(1, 201)
    np.testing.assert_allclose(y, 1.0 - 0.8 ** k, rtol=0, atol=1e-12)


@pytest.mark.parametrize("delay", [1, 3, 10])
def test_leading_zeros_of_num_delay_the_response_by_exactly_that_many_samples(delay):
    """num with ``delay`` leading zeros gives the undelayed plant's output shifted by
    exactly ``delay`` samples (rest before: y = 0), for a random input of 300 samples."""
    u = np.random.default_rng(delay).uniform(-1.0, 1.0, 300)
    fast = outputs(plant([0.11, 0.22, 0.11], DEN), u)
    slow_plant = plant([0.0] * delay + [0.11, 0.22, 0.11], DEN)
    slow = outputs(slow_plant, u)
    assert slow_plant.delay == delay
    np.testing.assert_array_equal(slow[:delay], 0.0)
    np.testing.assert_array_equal(slow[delay:], fast[:-delay])


def test_the_plant_starts_at_rest_at_y0_held_by_u_initial():
    """On the NS plant (DC gain 5 mm^2/kW), y0 = 2 mm^2 is held by u_initial = 0.4 kW: the
    output stays at 2 (to 1e-12) for 500 samples of that input, also with a 3-sample delay."""
    for num in ([0.1, 0.1], [0.0, 0.0, 0.0, 0.1, 0.1]):
        p = plant(num, [1.0, -0.96], y0=2.0)
        assert p.u_initial == pytest.approx(0.4)
        np.testing.assert_allclose(outputs(p, np.full(500, p.u_initial)), 2.0, atol=1e-12)


#: welding-ramp-down's preheat holds the plant's own rest, 80 K/s: the most |e| each law may
#: reach there (rcsmflc: 10 % of the rest; pid: at the set-point its output is the bias) and
#: the |e| it does reach when started from u = 0 instead of the rest input
BUMPLESS = {"rcsmflc": (8.0, {"u0": 0.0}), "pid": (1e-6, {"pid.u_bias": 0.0})}


@pytest.mark.parametrize("name", sorted(BUMPLESS))
def test_a_controller_takes_over_the_welding_plant_at_rest_at_80_without_a_bump(name):
    """welding-ramp-down starts the welding plant at rest at y0 = 80 K/s and sets no initial
    output: the run's first input is the plant's u_initial (80 / 29.73 = 2.691 kW) and over
    the 10 s preheat max |e| stays below 8 K/s for rcsmflc, 1e-6 K/s for pid.  Started from
    u = 0 (u0, u_bias = 0) the same laws exceed those bounds (76 and 8.7 K/s measured)."""
    bound, from_zero = BUMPLESS[name]
    scn = scenarios.load("welding-ramp-down", controller=name)
    u_initial = runner.discrete_plant(scn).u_initial
    assert u_initial == pytest.approx(80.0 / WeldingPlant(0.01, 0.0, 10.0).dc_gain)
    result = runner.run(scn)
    assert result.trace.u[0] == pytest.approx(u_initial, rel=1e-9)
    preheat = result.summary["phases"][0]
    assert preheat["name"] == "preheat" and preheat["max_abs_error"] < bound
    sets = [f"controller.{k}={v}" for k, v in from_zero.items()]
    bumped = runner.run(scenarios.load("welding-ramp-down", sets, controller=name))
    assert bumped.summary["phases"][0]["max_abs_error"] > bound


def test_dc_gain_and_u_initial_of_an_integrator_and_of_a_zero_dc_gain_plant():
    """An integrator 1 / (1 - z^-1) has an infinite DC gain and rests at any y0 with u = 0;
    a differencer 1 - z^-1 has DC gain 0 and u_initial 0."""
    integ = plant([1.0], [1.0, -1.0], y0=3.0, allow_unstable=True)
    assert integ.dc_gain == math.inf and integ.u_initial == 0.0
    np.testing.assert_array_equal(outputs(integ, np.zeros(10)), 3.0)
    diff = plant([1.0, -1.0], [1.0])
    assert diff.dc_gain == 0.0 and diff.u_initial == 0.0


def test_the_input_is_clipped_and_the_saturation_reported():
    """An input beyond u_max acts as u_max (the NS plant's first output is b_0 u_max =
    0.1 x 10 = 1.0, not 10) and saturation is +1; below u_min it is -1."""
    p = plant([0.1, 0.1], [1.0, -0.96], u_min=0.0, u_max=10.0)
    assert p.step(1e6).y_true == pytest.approx(1.0) and p.saturation == 1
    p.step(-5.0)
    assert p.saturation == -1


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_input_is_a_plant_fault(bad):
    """A NaN or infinite input never reaches the difference equation: PlantFault naming the
    step, and the plant's state (its next output for u = 1) is unchanged."""
    p = plant([0.2], [1.0, -0.8])
    with pytest.raises(PlantFault, match="step 0: non-finite input"):
        p.step(bad)
    assert p.step(1.0).y_true == pytest.approx(0.2)


def test_a_diverging_unstable_plant_stops_as_a_plant_fault():
    """With allow_unstable, a pole at 2 driven by u = 1 overflows after ~1025 samples:
    PlantFault "diverged" naming the pole, never an infinite output returned."""
    p = plant([1.0], [1.0, -2.0], allow_unstable=True)
    with pytest.raises(PlantFault, match=r"diverged.*\|z\| = 2"):
        for _ in range(2000):
            assert math.isfinite(p.step(1.0).y)


def test_measurement_noise_is_seeded():
    """Noise std 0.5: the same seed gives the same measured outputs, another seed others;
    the true output does not depend on the seed."""
    p = plant([0.2], [1.0, -0.8], noise_std=0.5)

    def run(seed):
        p.reset(seed)
        obs = [p.step(1.0) for _ in range(50)]
        return [o.y for o in obs], [o.y_true for o in obs]

    (a, ta), (b, _), (c, tc) = run(3), run(3), run(4)
    assert a == b and a != c and ta == tc


def test_a_library_users_bad_coefficients_are_refused_like_a_scenarios():
    """LTIPlant checks its coefficients itself (a ValueError naming the field): den[0] = 2."""
    with pytest.raises(ValueError, match=r"den\[0\] must be 1"):
        plant([1.0], [2.0, -0.5])


# -- scenarios: bad input -----------------------------------------------------------------------
def run_set(scenario: str, *sets: str) -> list[str]:
    return ["run", scenario, *[a for s in sets for a in ("--set", s)]]


@pytest.mark.parametrize("sets,words", [
    (["lti.num=[nan, 0.1]"], ["lti.num[0]", "finite"]),
    (["lti.den=[1, inf]"], ["lti.den[1]", "finite"]),
    (["lti.y0=nan"], ["lti.y0", "finite"]),
    (["lti.num=[]"], ["lti.num", "at least one coefficient"]),
    (["lti.num=[0, 0]"], ["lti.num", "nonzero"]),
    (["lti.den=[]"], ["lti.den", "at least one coefficient"]),
    (["lti.den=[0, 1]"], ["lti.den[0]", "must be 1", "got 0"]),
    (["lti.den=[2, -1.92]"], ["lti.den[0]", "must be 1", "divide"]),
    (["lti.den=[1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.1]"], ["lti.den", "order 11", "10"]),
    (["lti.num=[1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.1]"], ["lti.num", "order 11", "10"]),
    (["lti.u_min=10"], ["lti.u_min", "must be < u_max"]),
    (["lti.u_min=5", "lti.u_max=-5"], ["lti.u_min", "must be < u_max"]),
    (["lti.den=[1, -1.1]"], ["lti.den", "1.1", "allow_unstable"]),
    (["lti.den=[1, -1]"], ["lti.den", "|z| = 1,", "allow_unstable"]),
    (["lti.den=[1, -2, 1]"], ["lti.den", "allow_unstable"]),
    (["lti.num=[1e7]"], ["lti.num[0]", "1e+06"]),
    (["lti.u_max=1e7"], ["lti.u_max", "1e+06"]),
    (["lti.noise_std=-1"], ["lti.noise_std"]),
    (["lti.sample_period_s=0"], ["lti.sample_period_s"]),
    (["phases.0.end=1e7"], ["phases[0].end", "(output units)"]),
    (["lti.y0=100"], ["lti.y0", "u = y0 / DC gain = 20", "[0, 10]"]),
    (["lti.num=[1, -1]", "lti.y0=1"], ["lti.y0", "DC gain is 0"]),
    ([f"lti.num=[{', '.join(['0'] * 10_001)}, 1]"], ["lti.num", "delay of 10001 samples"]),
    (["lti.allow_unstable=1"], ["lti.allow_unstable", "true or false"]),
    (["lti.bogus=1"], ["lti.bogus", "allowed"]),
])
def test_bad_lti_input_exits_2_naming_the_field(refused, sets, words):
    """Each bad [lti] input (NaN/inf, empty num, den[0] = 0 or != 1, order above 10,
    u_min >= u_max, an unstable pole, a magnitude beyond the bounds, a y0 no input within
    the limits holds at rest) exits 2 with one line naming the field, writing nothing."""
    refused(run_set(NS, *sets), *words)


def test_a_stable_pole_just_inside_the_unit_circle_is_accepted():
    """Poles 0.93 +- 0.34j (|z| = 0.99, den = [1, -1.86, 0.9801]) are inside the circle: the
    scenario loads; |z| = 1.0 exactly (den = [1, -1.86, 1]) is refused."""
    assert np.abs(lti.poles([1.0, -1.86, 0.9801])).max() == pytest.approx(0.99)
    scenarios.load(NS, ["lti.den=[1, -1.86, 0.9801]"])
    with pytest.raises(scenarios.ConfigError, match=r"lti\.den has a pole at \|z\| = 1,"):
        scenarios.load(NS, ["lti.den=[1, -1.86, 1]"])


def test_allow_unstable_accepts_an_unstable_plant(cli_json):
    """allow_unstable = true runs a pole at 1.1 (exit 0; the output grows to ~1e61 mm^2 in
    1500 samples with the torch at its limit, so the run does not converge)."""
    s = cli_json(NS, "--set", "lti.den=[1, -1.1]", "--set", "lti.allow_unstable=true",
                 "--no-rrd")
    assert s["converged"] is False and s["phases"][0]["final_abs_error"] > 1e50


@pytest.mark.parametrize("argv,words", [
    (run_set("rover-uphill", "lti.num=[1]"), ["lti", "only for the lti plant", "rover"]),
    (run_set(NS, "welding.u_max=1"), ["welding", "only for the welding plant", "'lti'"]),
    (run_set(NS, "terrain.transition_m=1"), ["terrain", "rover", "'lti'"]),
    (run_set("welding-step", "lti.num=[1]"), ["lti", "only for the lti plant", "'welding'"]),
])
def test_another_plants_section_is_refused(refused, argv, words):
    """[lti] on a rover or welding scenario, and [welding] or [terrain] on an lti one, would
    be ignored: exit 2 naming the section and the plants."""
    refused(argv, *words)


def test_an_lti_scenario_without_its_section_names_lti_num(refused, tmp_path):
    """plant = "lti" with no [lti] table is refused naming lti.num (not a crash, and not a
    plant with no numerator)."""
    path = tmp_path / "no-lti.toml"
    path.write_text('plant = "lti"\n[[phases]]\nend = 1.0\n', encoding="utf-8")
    refused(["run", str(path)], "lti.num", "at least one coefficient")


def test_set_takes_coefficient_lists():
    """``--set lti.num=[...]`` / ``lti.den=[...]`` replace the coefficients (TOML arrays):
    the plant then has DC gain 0.2 / 0.2 = 1, not NS's 5."""
    scn = scenarios.load(NS, ["lti.num=[0.2]", "lti.den=[1, -0.8]"])
    assert scn.lti.num == [0.2] and scn.lti.den == [1.0, -0.8]
    assert lti.dc_gain(scn.lti.num, scn.lti.den) == pytest.approx(1.0)


# -- the shipped NS and HZ scenarios ------------------------------------------------------------
@pytest.mark.parametrize("name,gain", [(NS, 5.0), (HZ, 1.48)])
def test_the_shipped_scenarios_are_the_stated_plants(name, gain):
    """NS is first order (one pole, 0.96) and HZ second order (poles 0.96 and 0.9) with one
    zero at z = -1 and one at 0.63 (relative degree one, Tustin); DC gains 5 mm^2/kW and
    1.48 mm/kW, as their files state."""
    scn = scenarios.load(name)
    num, den = scn.lti.num, scn.lti.den
    assert lti.dc_gain(num, den) == pytest.approx(gain, rel=1e-9)
    p = np.sort(np.abs(lti.poles(den)))
    z = np.sort(np.roots(num).real)
    want_p, want_z = ([0.96], [-1.0]) if name == NS else ([0.9, 0.96], [-1.0, 0.63])
    np.testing.assert_allclose(p, want_p)
    np.testing.assert_allclose(z, want_z)


@pytest.mark.parametrize("name,settle_max_s", [(NS, 8.0), (HZ, 10.0)])
def test_the_shipped_scenarios_converge_with_the_default_controller(cli_json, name,
                                                                    settle_max_s):
    """RC-SMFLC with its defaults settles each step into the 2 % band (measured: NS 7.05 s,
    HZ 9.33 s of 15) with a final |e| under 1 % of the set-point range (SPEC section 5;
    measured 0.0029 of 20 mm^2 and 0.0016 of 6 mm)."""
    s = cli_json(name, "--no-rrd")
    ph = s["phases"][0]
    assert s["plant"] == "lti" and s["converged"] is True
    assert ph["settling_time_s"] <= settle_max_s
    span = scenarios.load(name).phases[0].end
    assert ph["final_abs_error"] <= 0.01 * span


@pytest.mark.parametrize("name", [NS, HZ])
def test_the_tuned_pi_settles_each_shipped_step_within_half_a_second(cli_json, name):
    """The shipped PI gains (least IAE, a grid stated in the file) settle NS in 0.20 s and
    HZ in 0.44 s with IAE 1.34 and 0.757 (a mistyped gain misses by far more)."""
    s = cli_json(name, "--controller", "pid", "--no-rrd")
    ph = s["phases"][0]
    assert ph["settling_time_s"] <= 0.5
    assert ph["iae"] == pytest.approx({NS: 1.3366, HZ: 0.7573}[name], rel=1e-3)


def test_an_lti_run_writes_a_recording_rerun_verifies_with_unit_free_names(cli, tmp_path):
    """`rcsmflc run` on an lti scenario writes a file `rerun rrd verify` accepts, whose
    series are output/y, output/y_true, output/y_d, error/e, input/u (no K/s or kW names)."""
    from rerun.chunk import RrdReader

    path = tmp_path / "hz.rrd"
    rc, _, err = cli(["run", HZ, "--rrd", str(path), "--quiet"])
    assert rc == 0, err
    proc = subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    ents = {c.entity_path.lstrip("/") for c in RrdReader(path).stream().to_chunks()}
    for p in ("output/y", "output/y_true", "output/y_d", "error/e", "input/u",
              "rc/bracket/universe_lo", "rc/delta"):
        assert p in ents, p
    assert not [e for e in ents if e.endswith(("_kw", "_k_per_s"))]


def test_compare_runs_on_an_lti_scenario(cli, tmp_path):
    """`rcsmflc compare` on NS runs RC-SMFLC (both), and the PI the file configures, and
    writes one recording with each controller's output/y_true/<name>."""
    from rerun.chunk import RrdReader

    path = tmp_path / "c.rrd"
    rc, out, err = cli(["compare", NS, "--rrd", str(path), "--json"])
    assert rc == 0, err
    data = json.loads(out)
    names = [r["controller"] for r in data["controllers"]]
    assert names == ["rcsmflc", "rcsmflc-faithful", "pid"]
    ents = {c.entity_path.lstrip("/") for c in RrdReader(path).stream().to_chunks()}
    assert all(f"output/y_true/{n}" in ents for n in names)
