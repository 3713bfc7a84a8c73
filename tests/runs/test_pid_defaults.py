"""A ``pid`` without gains (issue 31, point 2): critically damped on the rover, warned of
elsewhere; gains given are the user's own ("manual").

Real runs of scenario files written the way a user writes one (no ``[controller.pid]``),
shortened to a few seconds of plant time.
"""

from __future__ import annotations

import pytest

from rcsmflc.config import forget_warnings
from rcsmflc.runs import laws
from rcsmflc.runs import scenario as scenarios

ROVER_FILE = """\
description = "a user's own rover scenario, without [controller.pid]"
plant = "rover"
[speed]
target_mps = 4.2
ramp_s = 3.0
[terrain]
segments = [{ length_m = 10.0, grade = 0.0 }, { length_m = 15.0, grade = 0.08 }]
"""

LTI_FILE = """\
description = "a user's own lti scenario, without [controller.pid]"
plant = "lti"
[lti]
num = [0.11, 0.22, 0.11]
den = [1.0, -1.59, 0.6048]
sample_period_s = 0.01
u_min = 0.0
u_max = 10.0
[[phases]]
name = "step"
duration_s = 2.0
start = 50.0
end = 50.0
[metrics]
band_rel = 0.02
"""

UNTUNED = "no gains given"


@pytest.fixture
def scenario_file(tmp_path):
    def write(text: str, name: str = "mine.toml") -> str:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        forget_warnings()  # each test sees its own warnings, as each command does
        return str(path)

    return write


def test_rover_pid_without_gains_is_critically_damped(scenario_file, cli_json):
    """A rover file without [controller.pid] runs pid with the critical-damping gains of
    the robot's m_eff (the JSON's "pid": tuning "critical-damping", kp = kd = 0, ki =
    m_eff Kp^2 / 4 = 1075 N/(m/s s) for the 43 kg rover at Kp = 10/s, to 1e-9), the gains
    the shipped rover-uphill's explicit tuning gives."""
    s = cli_json(scenario_file(ROVER_FILE), "--controller", "pid", "--no-rrd")
    m_eff = s["mass_kg"] + s["reflected_inertia_kg"]
    assert s["pid"]["tuning"] == "critical-damping"
    assert s["pid"]["kp"] == 0.0 and s["pid"]["kd"] == 0.0
    assert s["pid"]["ki"] == pytest.approx(m_eff * 10.0 ** 2 / 4.0, rel=1e-9)
    shipped = laws.params_of(scenarios.load("rover-uphill"), "pid")
    assert shipped == laws.params_of(scenarios.load(scenario_file(ROVER_FILE)), "pid")


def test_rover_pid_without_gains_settles_the_grade(scenario_file, cli_json):
    """The default-tuned PI holds the speed on the 8 % grade: the grade phase ends within
    +-0.05 m/s (final |e| <= 0.05), where the untuned kp 0.05, ki 0.1 let it sag."""
    s = cli_json(scenario_file(ROVER_FILE), "--controller", "pid", "--no-rrd")
    assert s["phases"][-1]["final_abs_error"] <= 0.05, s["phases"][-1]
    untuned = cli_json(scenario_file(ROVER_FILE), "--controller", "pid", "--no-rrd", "--set",
                       "controller.pid.tuning=manual")
    assert untuned["phases"][-1]["final_abs_error"] > 0.05, untuned["phases"][-1]


def test_rover_pid_gains_given_stay_manual(scenario_file, cli_json):
    """A gain given by the user keeps tuning "manual" with the gains as given (ki 500)."""
    s = cli_json(scenario_file(ROVER_FILE), "--controller", "pid", "--no-rrd", "--set",
                 "controller.pid.ki=500")
    assert s["pid"] == {"tuning": "manual", "kp": 0.05, "ki": 500.0, "kd": 0.0}


def test_rover_heading_pid_without_gains_is_critically_damped(scenario_file):
    """The heading loop's pid without [heading.pid] gets the same default (its raw
    parameters carry tuning "critical-damping"), as the shipped rover-sideslope sets it."""
    scn = scenarios.load(scenario_file(ROVER_FILE), ["heading.controller=pid"])
    assert laws.heading_params(scn) == {"tuning": "critical-damping"}


def test_lti_pid_without_gains_warns_once_in_one_line(scenario_file, cli):
    """On an lti plant a pid without gains runs the placeholder gains with one warning line
    on stderr naming controller.pid and saying the gains are untuned."""
    rc, out, err = cli(["run", scenario_file(LTI_FILE), "--controller", "pid", "--json",
                        "--no-rrd"])
    assert rc == 0, err
    lines = [ln for ln in err.splitlines() if UNTUNED in ln]
    assert len(lines) == 1, err
    assert lines[0].startswith("rcsmflc: warning: controller.pid:") and "untuned" in lines[0]


def test_lti_pid_with_gains_does_not_warn(scenario_file, cli):
    """The same file with kp and ki given runs without the warning."""
    rc, _, err = cli(["run", scenario_file(LTI_FILE), "--controller", "pid", "--no-rrd",
                      "--set", "controller.pid.kp=0.316", "--set", "controller.pid.ki=3.51"])
    assert rc == 0, err
    assert UNTUNED not in err


def test_pid_untuned_reads_the_resolved_parameters(scenario_file):
    """pid_untuned is true for the lti file's pid without gains, false for the rover's
    default and for the shipped welding-step's gains."""
    forget_warnings()
    assert laws.pid_untuned(laws.params_of(scenarios.load(scenario_file(LTI_FILE)), "pid"))
    assert not laws.pid_untuned(laws.params_of(scenarios.load(scenario_file(ROVER_FILE)),
                                               "pid"))
    assert not laws.pid_untuned(laws.params_of(scenarios.load("welding-step"), "pid"))


def test_pid_tuned_says_where_the_defaults_run_a_tuned_pid(scenario_file, capsys):
    """pid_tuned (what compare and plot ask for their default controllers): true for the
    rover file's default and for welding-step's gains, false for the lti file without gains
    and for a rover pid set to tuning = "manual" without gains; it prints nothing."""
    rover = scenarios.load(scenario_file(ROVER_FILE))
    capsys.readouterr()
    assert laws.pid_tuned(rover)
    assert laws.pid_tuned(scenarios.load("welding-step"))
    assert not laws.pid_tuned(scenarios.load(scenario_file(LTI_FILE)))
    assert not laws.pid_tuned(scenarios.load(scenario_file(ROVER_FILE),
                                             ["controller.pid.tuning=manual"]))
    assert capsys.readouterr().err == ""


def test_plot_draws_the_pid_where_it_is_tuned(scenario_file):
    """plot's default controllers: rcsmflc and pid on the rover file (tuned by default), and
    on the lti file without gains rcsmflc alone (no untuned PID by default)."""
    plot = pytest.importorskip("rcsmflc.views.plot")
    assert plot.controller_names(None, scenarios.load(scenario_file(ROVER_FILE))) == \
        ["rcsmflc", "pid"]
    assert plot.controller_names(None, scenarios.load(scenario_file(LTI_FILE))) == ["rcsmflc"]
    assert plot.controller_names("rcsmflc,pid", scenarios.load(scenario_file(LTI_FILE))) == \
        ["rcsmflc", "pid"]
