"""Scenario validation: every bad input is refused at load time, before any physics runs.

Each refusal is exit status 2 with one line on stderr naming the field (and what is
allowed), nothing on stdout, no traceback.  The inputs are those an audit found hanging,
overflowing, crashing or silently ignored; the bounds are those of ``rcsmflc.runs.scenario``.
The command line is driven in-process (the ``cli`` fixture calls ``rcsmflc.cli.main``).
"""

from __future__ import annotations

import pytest
from conftest import required_overrides

from rcsmflc.config import ConfigError
from rcsmflc.control.fuzzy import MAX_SUBSETS
from rcsmflc.runs import scenario as scenarios

#: a line of an error message is short: the field, the range and the value, no 300 digits


def run_set(scenario: str, *sets: str) -> list[str]:
    """``run SCENARIO --set S ...`` as argv."""
    return ["run", scenario, *[a for s in sets for a in ("--set", s)]]


# -- the step cap: no accepted input runs for hours -------------------------------------------
@pytest.mark.parametrize("sets,field", [
    (["welding.sample_period_s=1e-7"], "welding.sample_period_s"),
    (["phases.0.duration_s=1e5"], "phases[0].duration_s"),
    (["phases.0.duration_s=1e300"], "phases[0].duration_s"),
])
def test_welding_runs_longer_than_the_step_cap_are_refused(refused, sets, field):
    """A welding run of more than MAX_STEPS samples (or a sample period below 1 us) is
    refused naming the field that makes it long."""
    refused(run_set("welding-step", *sets), field)


def test_ilc_trials_times_samples_over_the_step_cap_is_refused(refused):
    """ILC trials that are each allowed but together exceed the step cap are refused,
    naming the phases and the trials."""
    refused(run_set("welding-step", "controller.ilc.trials=1000") + ["--controller", "ilc"],
            "phases", "controller.ilc.trials")


@pytest.mark.parametrize("sets,field", [
    (["rover.max_duration_s=2", "rover.timestep_s=1e-300"], "rover.timestep_s"),
    (["rover.timestep_s=0.2"], "rover.timestep_s"),
    (["rover.timestep_s=10"], "rover.timestep_s"),
    (["rover.max_duration_s=1e300"], "rover.max_duration_s"),
    (["speed.ramp_s=1e300"], "speed.ramp_s"),
])
def test_rover_timestep_out_of_range_or_too_many_steps_is_refused(refused, sets, field):
    """A rover physics timestep outside [0.1 ms, 10 ms], or a time limit of more than
    MAX_STEPS steps, is refused naming the field."""
    refused(run_set("rover-uphill", *sets), field)


@pytest.mark.parametrize("value", ["1e9", "1e300"])
def test_a_huge_rolling_terrain_is_refused_before_it_is_built(refused, value):
    """A rolling terrain longer than MAX_TERRAIN_M is refused even when max_duration_s
    keeps the run short (building the ground would never end)."""
    refused(run_set("rover-rolling", "rover.max_duration_s=2", f"terrain.rolling_length_m={value}"),
            "terrain.rolling_length_m")


# -- controller parameters -------------------------------------------------------------------
def test_ilc_trials_has_an_upper_bound(refused):
    """controller.ilc.trials = 1e7 is refused naming the field and its range."""
    refused(run_set("welding-step", "controller.ilc.trials=1e7") + ["--controller", "ilc"],
            "controller.ilc.trials", "1000")


def test_n_subsets_has_an_upper_bound(refused):
    """controller.diagonal-flc.n_subsets = 1e7 is refused, stating the maximum."""
    refused(run_set("welding-step", "controller.diagonal-flc.n_subsets=1e7")
            + ["--controller", "diagonal-flc"], "controller.diagonal-flc.n_subsets",
            str(MAX_SUBSETS))


def test_1e300_is_not_an_integer(refused):
    """A float too large to be an exact integer (1e300) is refused where an integer is
    expected."""
    refused(run_set("welding-step", "controller.diagonal-flc.n_subsets=1e300"),
            "controller.diagonal-flc.n_subsets", "expected an integer")


@pytest.mark.parametrize("key", ["controller.pid", "controller.none"])
def test_a_controller_section_that_is_not_a_table_is_refused(refused, key):
    """``--set controller.pid=5`` is refused saying a table is expected (not a TypeError)."""
    refused(run_set("welding-step", f"{key}=5"), key, "expected a table")


@pytest.mark.parametrize("assignment", ["controller.rcsmflc.n_subsets=garbage",
                                        "controller.rcsmflc-faithful=5"])
def test_an_rc_smflc_sub_table_is_refused(refused, assignment):
    """A [controller.rcsmflc*] table, which neither law reads, is refused and the message
    says the parameters go in [controller]."""
    key = assignment.split("=")[0].rsplit(".n_subsets", 1)[0]
    refused(run_set("welding-step", assignment), key, "[controller]")


@pytest.mark.parametrize("value", ["true", "false"])
def test_a_bool_is_not_a_number_choice(refused, value):
    """controller.initial_mode = true is refused although true == 1 in Python."""
    refused(run_set("welding-step", f"controller.initial_mode={value}"), "controller.initial_mode")


def test_a_bool_is_not_a_number(refused):
    """A bool where a number is expected (welding.u_max = true) is refused."""
    refused(run_set("welding-step", "welding.u_max=true"), "welding.u_max", "expected a number")


def test_hybrid_gain_that_overflows_is_refused(refused):
    """hybrid.kp = 1e308 (a NaN force at the first step) is refused with its range."""
    refused(run_set("rover-uphill", "hybrid.kp=1e308"), "hybrid.kp")


# -- seed --------------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["welding-step", "rover-uphill"])
@pytest.mark.parametrize("how", ["--seed", "--set"])
def test_a_negative_seed_is_refused_naming_seed(refused, scenario, how):
    """seed = -1, by --seed or --set, exits 2 naming seed and its range on either plant."""
    argv = ["run", scenario, "--seed", "-1"] if how == "--seed" else run_set(scenario, "seed=-1")
    refused(argv, "seed", str(scenarios.MAX_SEED))


def test_a_negative_seed_in_a_file_is_refused(tmp_path):
    """``seed = -3`` in a scenario file is a ConfigError naming seed."""
    path = tmp_path / "s.toml"
    path.write_text('base = "welding-step"\nseed = -3\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"^seed "):
        scenarios.load(str(path))


# -- loading files ------------------------------------------------------------------------------
def test_a_cycle_of_bases_is_named(tmp_path, refused):
    """Two files naming each other as base give one error naming the cycle (no
    RecursionError)."""
    (tmp_path / "a.toml").write_text('base = "b.toml"\n', encoding="utf-8")
    (tmp_path / "b.toml").write_text('base = "a.toml"\nplant = "welding"\n', encoding="utf-8")
    refused(["run", str(tmp_path / "a.toml")], "base", "a.toml -> b.toml -> a.toml")


def test_a_file_that_is_not_utf8_is_refused(tmp_path, refused):
    """A UTF-16 scenario file is refused saying it is not UTF-8."""
    path = tmp_path / "u16.toml"
    path.write_text('plant = "welding"\n', encoding="utf-16")
    refused(["run", str(path)], str(path), "UTF-8")


def test_base_is_relative_to_the_file_that_names_it(tmp_path, monkeypatch):
    """``base = "parent.toml"`` in sub/child.toml is read from sub/, whatever the working
    directory."""
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "parent.toml").write_text('plant = "welding"\n[[phases]]\nend = 5.0\n',
                                     encoding="utf-8")
    (sub / "child.toml").write_text('base = "parent.toml"\n[welding]\ny0 = 1.0\n',
                                    encoding="utf-8")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    scn = scenarios.load("../sub/child.toml")
    assert (scn.phases[0].end, scn.welding.y0) == (5.0, 1.0)


def test_a_builtin_base_still_works_from_a_file_elsewhere(tmp_path):
    """``base = "welding-step"`` in a file outside scenarios/ extends the built-in."""
    path = tmp_path / "mine.toml"
    path.write_text('base = "welding-step"\n[welding]\ny0 = 2.0\n', encoding="utf-8")
    scn = scenarios.load(str(path))
    assert scn.plant == "welding" and scn.welding.y0 == 2.0 and scn.phases[0].end == 50.0


@pytest.mark.parametrize("name", ["", "  "])
def test_an_empty_scenario_name_says_so(refused, name):
    """``rcsmflc run ""`` says the name is empty and where names come from."""
    refused(["run", name], "empty", "rcsmflc list", "welding-step")


# -- finite physical bounds on set-points and plant parameters --------------------------------
@pytest.mark.parametrize("scenario,assignment,field", [
    ("welding-step", "phases.0.end=1e308", "phases[0].end"),
    ("welding-step", "phases.0.start=-1e5", "phases[0].start"),
    ("welding-step", "welding.u_min=-1e308", "welding.u_min"),
    ("welding-step", "welding.u_max=1e308", "welding.u_max"),
    ("welding-step", "welding.y0=1e300", "welding.y0"),
    ("welding-step", "welding.noise_std=1e300", "welding.noise_std"),
    ("rover-uphill", "speed.target_mps=1e300", "speed.target_mps"),
    ("rover-uphill", "terrain.segments.0.length_m=1e300", "terrain.segments[0].length_m"),
    ("rover-uphill", "terrain.segments.1.grade=3", "terrain.segments[1].grade"),
    ("rover-uphill", "terrain.segments.1.length_m=4999", "terrain.segments"),
    ("rover-uphill", "rover.payload_kg=1e300", "rover.payload_kg"),
    ("rover-uphill", "rover.wheel_radius_m=1e300", "rover.wheel_radius_m"),
    ("rover-uphill", "noise.velocity_std=1e300", "noise.velocity_std"),
    ("rover-uphill", "terrain.roughness_m=1e300", "terrain.roughness_m"),
])
def test_values_beyond_their_physical_bound_are_refused(refused, scenario, assignment, field):
    """A set-point or plant parameter beyond its finite physical bound is refused with one
    short line naming the field (nothing overflows to inf in the run)."""
    refused(run_set(scenario, assignment), field)


def test_a_huge_setpoint_in_a_file_is_refused(tmp_path):
    """``end = 1e308`` in a file (which ran to "converged: true" with |e| = inf) is a
    ConfigError naming phases[0].end and its range."""
    path = tmp_path / "huge.toml"
    path.write_text('plant = "welding"\n[[phases]]\nend = 1e308\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"phases\[0\]\.end must be in \[-10000, 10000\]"):
        scenarios.load(str(path))


def test_too_many_terrain_segments_are_refused(refused):
    """A profile of more than MAX_SEGMENTS segments is refused naming terrain.segments."""
    many = ", ".join(["{length_m = 1.0}"] * (scenarios.MAX_SEGMENTS + 1))
    refused(run_set("rover-uphill", f"terrain.segments=[{many}]", "terrain.transition_m=0"),
            "terrain.segments", str(scenarios.MAX_SEGMENTS))


@pytest.mark.parametrize("value", ["-1", "100"])
def test_rolling_max_grade_errors_name_rolling_max_grade(refused, value):
    """A bad terrain.rolling_max_grade is reported under that name, not as terrain.max_grade
    or a generated segment."""
    line = refused(run_set("rover-rolling", f"terrain.rolling_max_grade={value}"),
                   "terrain.rolling_max_grade")
    assert "segments" not in line


def test_a_generated_grade_too_steep_for_the_motors_names_rolling_max_grade(refused):
    """A rolling profile whose generated grades the loaded motors cannot hold (an allowed
    rolling_max_grade, a heavy payload) is reported under terrain.rolling_max_grade, not as
    a terrain.segments entry the user never wrote."""
    line = refused(run_set("rover-rolling", "terrain.rolling_max_grade=0.5",
                           "rover.payload_kg=30"), "terrain.rolling_max_grade", "motors")
    assert "segments[" not in line


def test_big_numbers_in_messages_are_short(refused):
    """rover.payload_kg = 1e300 gives a message with 1e+300, not a 300-digit number."""
    line = refused(run_set("rover-uphill", "rover.payload_kg=1e300"), "1e+300")
    assert "000000000" not in line


# -- the other plant's sections ----------------------------------------------------------------
@pytest.mark.parametrize("scenario,assignment,section,plant", [
    ("rover-uphill", "welding.u_max=1", "welding", "rover"),
    ("rover-uphill", "phases=[{end=1}]", "phases", "rover"),
    ("rover-uphill", "phases.0.duration_s=1", "phases", "rover"),
    ("welding-step", "terrain.rolling=true", "terrain", "welding"),
    ("welding-step", "speed.target_mps=1", "speed", "welding"),
    ("welding-step", "hybrid.kp=1", "hybrid", "welding"),
])
def test_a_section_of_the_other_plant_is_refused(refused, scenario, assignment, section, plant):
    """A section the scenario's plant would ignore is refused, naming the section and the
    scenario's plant."""
    line = refused(run_set(scenario, assignment), f"{section}: only for the", f"'{plant}'")
    assert "expected a list" not in line


# -- what is accepted --------------------------------------------------------------------------
def test_every_builtin_scenario_loads_with_every_controller():
    """Every shipped scenario, with every registered controller, is within every bound
    (the caps lie above all of them)."""
    from rcsmflc.control import base as controllers

    for name in scenarios.builtin():
        for ctl in controllers.names():
            scn = scenarios.load(name, required_overrides(ctl), controller=ctl)
            assert scn.controller_name == ctl


@pytest.mark.parametrize("name", sorted(scenarios.builtin()))
def test_every_builtin_scenarios_controller_table_holds_only_name(name):
    """Issue 12, part 2: one RC-SMFLC setting for every plant.  The top-level
    ``[controller]`` table of every shipped scenario (with what it inherits from its
    ``base``) holds only ``name``; the baselines' ``[controller.NAME]`` sub-tables may hold
    their gains and model estimates."""
    section = scenarios.load(name).controller
    flat = sorted(k for k, v in section.items() if not isinstance(v, dict))
    assert flat == ["name"], f"{name}: [controller] sets {flat}, not only name"


def test_the_largest_allowed_values_load():
    """The bounds are inclusive: the upper limits themselves are accepted."""
    scenarios.load("welding-step", [f"welding.u_max={scenarios.MAX_ABS_POWER_KW}",
                                    f"phases.0.end={scenarios.MAX_ABS_RATE_K_PER_S}",
                                    f"seed={scenarios.MAX_SEED}",
                                    f"controller.n_subsets={MAX_SUBSETS}"])
    scenarios.load("rover-uphill", [f"rover.timestep_s={scenarios.TIMESTEP_RANGE_S[1]}",
                                    f"rover.payload_kg={scenarios.MAX_PAYLOAD_KG}",
                                    f"speed.target_mps={scenarios.MAX_SPEED_MPS}"])


def test_a_plant_that_is_a_list_is_refused(refused):
    """``--set plant=[1]`` is refused naming plant and the allowed plants (no TypeError)."""
    refused(run_set("welding-step", "plant=[1]"), "plant", "'welding', 'rover'")


def test_a_base_path_with_a_nul_is_refused(tmp_path, refused):
    """A base whose path holds a NUL character is refused naming base (no ValueError)."""
    path = tmp_path / "nul.toml"
    path.write_text('base = "a\\u0000.toml"\n', encoding="utf-8")
    refused(["run", str(path)], "base:", "cannot read")


def test_a_transition_that_does_not_fit_is_refused_with_g_formatted_numbers(refused):
    """terrain.transition_m = 1e15 is refused before the run naming terrain.transition_m,
    the number written 1e+15 (not sixteen digits)."""
    line = refused(run_set("rover-uphill", "terrain.transition_m=1e15"), "terrain.transition_m",
                   "1e+15")
    assert "000000" not in line


@pytest.mark.parametrize("controller,sets,field", [
    ("rcsmflc", ["controller.event_period_s=1e308"], "controller.event_period_s"),
    ("rcsmflc", ["controller.bracket_margin=1e308"], "controller.bracket_margin"),
    ("rcsmflc", ["controller.ramp_drift=2"], "controller.ramp_drift"),
    ("rcsmflc", ["controller.ramp_first_frac=0"], "controller.ramp_first_frac"),
    ("smc-bl", ["controller.smc-bl.k_gain=0"], "controller.smc-bl.k_gain"),
    ("smflc", ["controller.smflc.g_gain=0"], "controller.smflc.k_gain"),
    ("smc-bl", ["controller.smc-bl.phi_rule=accuracy", "controller.smc-bl.epsilon=1e-300",
                "controller.smc-bl.lam=1e-300"], "controller.smc-bl.epsilon"),
])
def test_controller_parameters_that_overflow_or_divide_by_zero_are_refused(
        refused, controller, sets, field):
    """A controller parameter that would overflow or divide by zero in the law (an internal
    error before) is refused at load time naming the field."""
    refused(run_set("welding-step", *sets) + ["--controller", controller], field)


# -- the sine set-point phase ------------------------------------------------------------------
@pytest.mark.parametrize("assignment,field", [
    ("phases.0.period_s=0", "phases[0].period_s"),
    ("phases.0.start=1", "phases[0].start"),
    ("phases.0.end=5", "phases[0].end"),
    ("phases.0.amplitude=1e5", "phases[0].amplitude"),
    ("phases.0.offset=1e5", "phases[0].offset"),
    ("phases.1.amplitude=3", "phases[1].amplitude"),
])
def test_a_bad_sine_phase_is_refused_naming_the_field(refused, assignment, field):
    """A sine phase needs period_s > 0 and no start or end (it starts at its offset and
    ends on its curve), and |amplitude| + |offset| within the output's bound; a sine's
    field on a ramp phase asks for kind = "sine".  One line naming the field."""
    refused(run_set("welding-sine", assignment), field)


def test_a_sine_phase_is_its_curve_and_the_next_phase_starts_where_it_ends(tmp_path):
    """welding-sine: 40 + 30 sin(2 pi t / 10 s) at each sample from the phase's start, then
    the hold at 40 K/s; a phase after a sine starts by default at the sine's last value
    (here its crest, 70 K/s, ramping to 0 over 1 s)."""
    import numpy as np

    from rcsmflc.runs.runner import phase_reference

    ref, phases, dt = phase_reference(scenarios.load("welding-sine"))
    t = dt * np.arange(1, 1001)
    assert np.allclose(ref[:1000], 40.0 + 30.0 * np.sin(2 * np.pi * t / 10.0))
    assert np.allclose(ref[1000:], 40.0)
    assert [p[0] for p in phases] == ["sine", "hold"]
    path = tmp_path / "crest.toml"
    path.write_text('base = "welding-step"\nphases = [\n  { duration_s = 2.5, kind = "sine", '
                    'amplitude = 30.0, period_s = 10.0, offset = 40.0 },\n'
                    '  { duration_s = 1.0, end = 0.0 },\n]\n', encoding="utf-8")
    ref, _, _ = phase_reference(scenarios.load(str(path)))
    assert ref[249] == pytest.approx(70.0) and ref[250] == pytest.approx(70.0 * 0.99)
