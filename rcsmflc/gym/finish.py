"""An episode's samples made into the :class:`~rcsmflc.runs.trace.RunResult` a rover run gives.

The same arrays, phases and summary fields as :func:`rcsmflc.runs.rover_run.run_rover` makes
after its loop, so an episode's ``info["summary"]`` is the summary ``rcsmflc run --json``
prints and its recording has the layout of ``rcsmflc run``'s.  (The run loop keeps this tail
inline; a ``finish`` split out of it would let both share one copy.)
"""

from __future__ import annotations

import numpy as np

from ..plants.rover import heading_from_quat, roll_pitch_from_quat
from ..runs import laws
from ..runs.metrics import PhaseSpan, rms, terrain_phase_starts
from ..runs.rover_run import _heading_trace, _resolved_gains
from ..runs.trace import RunResult, stop_message, summarize


def phases_of(scn, plant, x: np.ndarray) -> list[tuple[str, int, int, float]]:
    """The terrain phases ``(name, first, stop, grade)`` of the samples at positions ``x``."""
    profile = plant.profile
    phase_defs = terrain_phase_starts(x + plant.front_contact_m, profile.blend_starts_m)
    n = len(x)
    seg_names = [s.name for s in scn.terrain.segments] if not scn.terrain.rolling else []
    grades = [g for _, g in profile.segments]
    phases = []
    for i, a_idx in enumerate(phase_defs):
        b_idx = phase_defs[i + 1] if i + 1 < len(phase_defs) else n
        if b_idx <= a_idx:
            continue
        name = seg_names[i] if i < len(seg_names) and seg_names[i] else f"segment-{i}"
        phases.append((name, a_idx, b_idx, grades[i]))
    return phases


def segment_names(scn, plant) -> list[str]:
    """Each terrain segment's phase name, as :func:`phases_of` names it."""
    seg_names = [s.name for s in scn.terrain.segments] if not scn.terrain.rolling else []
    return [seg_names[i] if i < len(seg_names) and seg_names[i] else f"segment-{i}"
            for i in range(len(plant.profile.segments))]


def finish(ep, stop: BaseException | None) -> RunResult:
    """The :class:`RunResult` of episode ``ep`` (a :class:`rcsmflc.gym.env._Episode`);
    ``stop`` is the plant fault that ended it, if one did."""
    scn, plant, hyb, rec, ctl = ep.scn, ep.plant, ep.hyb, ep.rec, ep.inspect
    profile = plant.profile
    dt = plant.dt_s
    x_end = float(profile.total_length_m)
    v_target, ramp_s = scn.speed.target_mps, scn.speed.ramp_s
    a_ramp = v_target / ramp_s
    cols = rec.columns_as_arrays()
    x = cols["x_m"]
    u = cols["u"]
    t_s = np.arange(len(x)) * dt
    v_d = np.where(t_s < ramp_s, a_ramp * t_s, v_target)
    a_d = np.where(t_s < ramp_s, a_ramp, 0.0)
    poses = ep.pose_p.array()
    roll, pitch = roll_pitch_from_quat(poses[:, 3:])
    grade_pose = np.asarray(profile.grade_at(poses[:, 0]))
    extra = {
        "x_m": x,
        "grade": np.asarray(profile.grade_at(x)),
        "cross_grade": np.asarray(profile.cross_grade_at(x)),
        "f_ff_n": hyb.m_eff_kg * a_d,
        "saturated": np.abs(u) >= plant.u_max,
        "pose_step": np.asarray(ep.pose_k, dtype=np.int64), "pose": poses,
    }
    if ep.bodies:
        extra["body_pos"] = ep.body_p.array()
        extra["body_quat"] = ep.body_q.array()
    extra["torque_nm"] = plant.wheel_torque_nm(u)
    n = len(x)
    phases = phases_of(scn, plant, x)
    yaw_pose = heading_from_quat(poses[:, 3:])
    line_x = np.linspace(0.0, x_end, max(2, int(x_end) + 1))
    extra["line_xyz"] = np.column_stack([line_x, np.zeros_like(line_x),
                                         profile.height_at(line_x) + 0.01])
    extra["heading_pose_rad"] = yaw_pose
    if ep.h_rec is not None:
        extra["heading"] = _heading_trace(ep.h_rec, n, phases, dt * ep.h_every)
    trace = rec.trace([(nm, a, b) for nm, a, b, _ in phases], dt, v_d, extra, cols)
    band = scn.metrics.band_abs if scn.metrics.band_abs is not None else (
        scn.metrics.band_rel * v_target)
    spans = [PhaseSpan(nm, a, b, band, {"grade": g}) for nm, a, b, g in phases]
    e = trace.y_true - trace.y_d
    after5 = trace.t_s >= 5.0
    summary = summarize(
        scn, ctl, trace, spans, dt, ep.wall_s, discrete=False, plant_name="rover",
        max_abs_roll_rad=float(np.max(np.abs(roll))) if len(roll) else 0.0,
        max_abs_pitch_error_rad=float(np.max(np.abs(pitch - np.arctan(grade_pose))))
        if len(pitch) else 0.0,
        lateral_drift_m=float(np.max(np.abs(poses[:, 1]))) if len(poses) else 0.0,
        rms_error_after_5s=rms(e[after5]),
        saturated_fraction=float(np.mean(extra["saturated"])) if n else 0.0,
        mass_kg=plant.nominal_mass_kg, reflected_inertia_kg=plant.reflected_inertia_kg,
        payload_kg=plant.payload_kg, distance_m=float(x[-1]) if n else 0.0,
        robot=scn.rover.robot, wheels=plant.wheel_names, wheel_radius_m=plant.wheel_radius_m,
        front_contact_m=plant.front_contact_m,
        **_resolved_gains(ctl, laws.params_of(scn, ctl.name or None)),
    )
    summary["controller"] = ep.controller_name
    summary["held_nonfinite_measurements"] += hyb.held_nonfinite
    summary["converged"] = bool(summary["converged"] and n and x[-1] >= x_end)
    summary["max_abs_heading_error_rad"] = float(np.max(np.abs(yaw_pose))) if len(yaw_pose) \
        else 0.0
    heading = ep.heading
    summary["heading"] = {"controller": laws.heading_loop(scn).controller,
                          **({} if heading is None else {
                              "yaw_inertia_nm_s2": heading.rate.m_eff_kg,
                              "max_torque_nm": heading.rate.u_max,
                              "sample_period_s": dt * ep.h_every,
                              **_resolved_gains(heading.adaptive, laws.heading_params(scn))})}
    pose_k = np.asarray(ep.pose_k, dtype=np.int64)
    for ph, (_, a_idx, b_idx, _) in zip(summary["phases"], phases):
        sel = (pose_k >= a_idx) & (pose_k < b_idx)
        ph["max_abs_heading_error_rad"] = float(np.max(np.abs(yaw_pose[sel]))) if sel.any() \
            else None
        ph["lateral_drift_m"] = float(np.max(np.abs(poses[sel, 1]))) if sel.any() else None
    if stop is None and not (n and x[-1] >= x_end):
        summary["converged"] = False
        summary["stopped"] = f"time limit at {x[-1] if n else 0.0:.1f} m of {x_end:.1f} m"
    if stop is not None:
        summary["converged"] = False
        summary["stopped"] = stop_message(stop)
        return RunResult(summary, trace, scn, summary["stopped"], model=plant.model,
                         visuals=ep.visuals)
    return RunResult(summary, trace, scn, model=plant.model, visuals=ep.visuals)
