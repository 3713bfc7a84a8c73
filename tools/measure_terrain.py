"""Measure how faithfully each terrain kind renders its grade profile, and what a step costs.

Drives the rover with a plain speed P-loop plus grade feed-forward (this script only:
``F = m Kp (v_d - v) + m g grade(x)``) over flat / +10 % / -10 % / flat, and prints per
terrain kind:

(a) the grade under the robot measured as tan(chassis pitch) against the profile's grade,
    over each constant-grade stretch (0.5 m clear of the blends, so both axles are on it);
(b) vertical jitter on the flat run-in: std and peak-to-peak of the chassis height above the
    terrain and of the chassis vertical velocity (after the first ``--settle`` seconds);
(c) lateral drift (chassis y at the end) and max |roll|;
(d) microseconds per bare ``mj_step`` against per ``RoverPlant.step`` on the same torques.

Usage: ``python tools/measure_terrain.py [--transition 2.0] [--roughness 0.005]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout too

from rcsmflc.plants.rover import RoverPlant, roll_pitch_from_quat  # noqa: E402
from rcsmflc.plants.terrain import GradeProfile  # noqa: E402

V_D_MPS = 4.2
KP_PER_S = 2.0


def drive(plant: RoverPlant, profile: GradeProfile) -> dict:
    """One P-loop drive to the end of the profile; per-step logs as arrays."""
    n_max = int(2.0 * profile.total_length_m / V_D_MPS / plant.dt_s)
    pose = np.zeros((n_max, 7))
    vz = np.zeros(n_max)
    u_log = np.zeros(n_max)
    m, g = plant.nominal_mass_kg, plant.g
    obs = plant.reset(0)
    k = 0
    while k < n_max and obs.position_m < profile.total_length_m:
        u = m * KP_PER_S * (V_D_MPS - obs.y) + m * g * profile.grade_at(obs.position_m)
        obs = plant.step(u)
        pose[k] = plant.pose_view
        vz[k] = plant.data.qvel[2]
        u_log[k] = u
        k += 1
    return {"pose": pose[:k], "vz": vz[:k], "u": u_log[:k], "t": np.arange(1, k + 1) * plant.dt_s}


def time_steps(plant: RoverPlant, u: np.ndarray, repeats: int = 5) -> tuple[float, float]:
    """Best-of-``repeats`` µs per bare mj_step and per RoverPlant.step, same torque sequence."""
    m, d = plant.model, plant.data
    taus = plant.wheel_torque_nm(u).tolist()
    us = u.tolist()
    bare, stepped = [], []
    for _ in range(repeats):
        plant.reset(0)
        t0 = time.perf_counter()
        for tau in taus:
            d.ctrl[:] = tau
            mujoco.mj_step(m, d)
        bare.append(time.perf_counter() - t0)
        plant.reset(0)
        step = plant.step
        t0 = time.perf_counter()
        for f in us:
            step(f)
        stepped.append(time.perf_counter() - t0)
    return 1e6 * min(bare) / len(u), 1e6 * min(stepped) / len(u)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--transition", type=float, default=2.0, help="blend length, m")
    ap.add_argument("--roughness", type=float, default=0.005,
                    help="roughness std for the extra rough-heightfield run, m (0 = skip)")
    ap.add_argument("--settle", type=float, default=2.0, help="start-up time ignored, s")
    args = ap.parse_args()

    profile = GradeProfile([(30.0, 0.0), (40.0, 0.10), (40.0, -0.10), (20.0, 0.0)],
                           transition_m=args.transition)
    cases = [("segments", 0.0), ("heightfield", 0.0)]
    if args.roughness > 0.0:
        cases.append(("heightfield", args.roughness))
    print(f"profile {profile.segments}, transition {profile.transition_m} m, "
          f"P-loop Kp = {KP_PER_S}/s to {V_D_MPS} m/s, mujoco {mujoco.__version__}")
    for kind, rough in cases:
        plant = RoverPlant(profile, kind, roughness_m=rough)
        run = drive(plant, profile)
        x, y, z = run["pose"][:, 0], run["pose"][:, 1], run["pose"][:, 2]
        roll, pitch = roll_pitch_from_quat(run["pose"][:, 3:])
        settled = run["t"] > args.settle
        label = kind + (f" (roughness {1000 * rough:g} mm)" if rough else "")
        print(f"\n== {label}: {len(x)} steps of {1000 * plant.dt_s:g} ms")
        print("(a) grade = tan(pitch) vs profile, per constant stretch:")
        for i, (lo, hi) in enumerate(profile.constant_stretches_m(margin_m=0.5)):
            sel = settled & (x > lo) & (x < hi)
            err = np.tan(pitch[sel]) - profile.grade_at(x[sel])
            print(f"    seg {i} grade {profile.segments[i][1]:+.3f}  [{lo:6.1f}, {hi:6.1f}] m: "
                  f"mean err {err.mean():+.1e}  max |err| {np.abs(err).max():.1e}")
        lo, hi = profile.constant_stretches_m(margin_m=0.5)[0]
        sel = settled & (x > lo) & (x < hi)
        clearance = z[sel] - profile.height_at(x[sel])
        vz = run["vz"][sel]
        print(f"(b) flat stretch [{lo:.1f}, {hi:.1f}] m: height std {clearance.std():.1e} m, "
              f"p-p {np.ptp(clearance):.1e} m; vertical velocity std {vz.std():.1e} m/s, "
              f"p-p {np.ptp(vz):.1e} m/s")
        print(f"(c) lateral drift {y[-1]:+.1e} m over {x[-1]:.0f} m (max |y| "
              f"{np.abs(y).max():.1e} m), max |roll| {np.degrees(np.abs(roll).max()):.1e} deg")
        t_bare, t_plant = time_steps(plant, run["u"])
        print(f"(d) {t_bare:.1f} us per mj_step, {t_plant:.1f} us per RoverPlant.step "
              f"(+{t_plant - t_bare:.1f} us, {100 * (t_plant / t_bare - 1):+.0f} %)")


if __name__ == "__main__":
    main()
