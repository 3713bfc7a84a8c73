"""The PI baselines are tuned by their stated methods (SPEC §1.3), on real physics.

Rover: critical damping of the hybrid's error dynamics, ki = m_eff Kp^2 / 4 with the robot's
own m_eff, resolved at run time.  Welding: the least-IAE (kp, ki) of ``tools/tune_pi.py``.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys

import pytest

from rcsmflc.cli import main
from rcsmflc.config import build
from rcsmflc.control.baselines import PIDParams
from rcsmflc.resources import ROOT
from rcsmflc.runs import laws
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import run

#: a rover run of a few seconds: 3 x 6 m (the 2 m blends fit) at 4.2 m/s
TINY = ["terrain.segments.0.length_m=6", "terrain.segments.1.length_m=6",
        "terrain.segments.2.length_m=6"]


def _tool():
    spec = importlib.util.spec_from_file_location("tune_pi", ROOT / "tools" / "tune_pi.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_json(capsys, name: str, sets: list[str], *extra: str) -> dict:
    args = [a for s in sets for a in ("--set", s)]
    assert main(["run", name, "--controller", "pid", *args, *extra, "--json", "--no-rrd"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("robot", ["models/rover.xml", "models/diffbot.urdf"])
def test_rover_pi_is_critically_damped_for_the_robot_it_drives(capsys, robot):
    """The rover's PI integral gain is m_eff Kp^2 / 4 with m_eff = the run's mass_kg +
    reflected_inertia_kg and the scenario's hybrid Kp (10/s): 1075 N/(m/s·s) for the 43 kg
    rover, a different figure for the 20 kg diffbot; its proportional gain is 0."""
    s = run_json(capsys, "rover-uphill", TINY, "--robot", str(ROOT / robot))
    m_eff = s["mass_kg"] + s["reflected_inertia_kg"]
    kp = scenarios.load("rover-uphill").hybrid.kp
    assert s["pid"]["tuning"] == "critical-damping"
    assert s["pid"]["ki"] == pytest.approx(m_eff * kp**2 / 4.0, rel=1e-12)
    assert s["pid"]["kp"] == 0.0 and s["pid"]["kd"] == 0.0
    if robot.endswith("rover.xml"):
        assert s["pid"]["ki"] == pytest.approx(1075.0, rel=1e-9)
    else:
        assert abs(s["pid"]["ki"] - 1075.0) > 100.0


def test_unknown_payload_leaves_the_pi_at_the_nominal_mass(capsys):
    """A 20 kg payload the laws do not know changes the plant but not the PI's ki, which is
    tuned on the nominal m_eff (the JSON's mass_kg excludes the payload)."""
    s = run_json(capsys, "rover-uphill", TINY + ["rover.payload_kg=20"])
    assert s["payload_kg"] == 20.0
    assert s["pid"]["ki"] == pytest.approx(1075.0, rel=1e-9)


def test_hand_gains_need_manual_tuning(capsys):
    """A rover ki given by hand is used as given with tuning = 'manual', and refused in one
    line naming the field while the file's tuning rule would overwrite it."""
    s = run_json(capsys, "rover-uphill", TINY + ["controller.pid.tuning=manual",
                                                "controller.pid.ki=80"])
    assert s["pid"] == {"tuning": "manual", "kp": 0.05, "ki": 80.0, "kd": 0.0}
    assert main(["run", "rover-uphill", "--controller", "pid", "--set", "controller.pid.ki=80",
                 "--json", "--no-rrd"]) == 2
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert out.out == "" and len(lines) == 1 and "controller.pid.ki" in lines[0]


def test_critical_damping_on_the_welding_plant_is_a_one_line_exit_2(capsys):
    """The rule needs the rover's m_eff and hybrid Kp: asked for on the welding plant it
    exits 2 with one line naming controller.pid.tuning."""
    assert main(["run", "welding-step", "--controller", "pid", "--set",
                 "controller.pid.tuning=critical-damping", "--json", "--no-rrd"]) == 2
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert out.out == "" and len(lines) == 1 and "controller.pid.tuning" in lines[0]


def test_welding_pi_is_the_least_iae_search_result():
    """The welding-step file's PI gains are what tools/tune_pi.py's search finds, and no
    gain pair 10 % away in kp, ki or both gives the step a lower IAE."""
    tool = _tool()
    p = build(PIDParams, laws.params_of(scenarios.load("welding-step"), "pid"))
    kp, ki, best = tool.search("welding-step")
    assert (p.kp, p.ki) == (kp, ki)
    assert tool.neighbours_beating(p.kp, p.ki, 0.1) == []
    # and the search is no formality: the old hand gains are beaten 3-fold
    assert tool.iae(0.02, 0.2) > 3.0 * best


#: run in a child process: importing tools/welding_bound.py registers its two tool
#: controllers ("oracle-search", "playback"), which must not join the tests' registry
FLOOR_FIGURES = """
import json, sys
sys.path.insert(0, "tools")
import welding_bound as tool
from rcsmflc.runs import scenario as scenarios
from rcsmflc.runs.runner import discrete_plant
scn = scenarios.load("welding-step")
plant = discrete_plant(scn)
y_d, dt, u_max = scn.phases[0].end, scn.welding.sample_period_s, scn.welding.u_max
u_star = y_d / plant.dc_gain
h = tool.impulse_response(plant, tool.FLOOR_HORIZON)
u, claimed = tool.least_iae(h, y_d, dt, 0.0, u_max, u_star)
replayed = tool.replayed_iae(u)
capped, capped_iae = tool.least_iae(h, y_d, dt, 0.0, u_star, u_star)
print(json.dumps({"h_min": float(h.min()), "claimed": claimed, "replayed": replayed,
                  "capped_off_u_star": float(abs(capped - u_star).max()),
                  "capped_iae": capped_iae}))
"""


def test_welding_floor_is_a_floor_and_u_star_at_once_is_the_best_without_overdrive():
    """tools/welding_bound.py's least-IAE input is a real floor: replayed through the real
    plant it gives the IAE the linear programme claims (2.02), below the tuned PI's (2.51);
    and with the input capped at u* the optimum is u* from the first sample (IAE 13.35),
    since the plant's impulse response is positive."""
    out = subprocess.run([sys.executable, "-c", FLOOR_FIGURES], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    f = json.loads(out)
    pi_iae = run(scenarios.load("welding-step", [], "pid")).summary["phases"][0]["iae"]
    assert f["h_min"] > 0
    assert abs(f["replayed"] - f["claimed"]) < 1e-6
    assert 1.5 < f["claimed"] < pi_iae
    assert f["capped_off_u_star"] < 1e-6 and 13.0 < f["capped_iae"] < 13.5
