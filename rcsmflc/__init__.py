"""rcsmflc: the Reduced-Complexity Sliding-Mode Fuzzy-Logic Controller of Tzafestas & Rigatos
(1999), its baselines, and the plants it is judged on (MuJoCo rover, arc-welding model).

The two entry points for Python users::

    from rcsmflc import make_controller
    ctl = make_controller("rcsmflc", dt_s=0.01, u_min=0.0, u_max=10.0)
    u = ctl.update(y, y_d)                      # in your own loop, once per sample

    import rcsmflc
    result = rcsmflc.run("welding-step", controller="pid")
    result.summary["phases"][0]["iae"], result.trace.y     # the --json summary, numpy arrays

The packages: :mod:`rcsmflc.control` (the laws), :mod:`rcsmflc.plants`, :mod:`rcsmflc.runs`
(scenarios, run loops, metrics, sweeps), :mod:`rcsmflc.views` (recordings, figures); see
docs/design.md.  Importing this module imports none of them: each function below imports
what it needs when called.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

# dm_control's mjcf module imports its renderer on import; nothing here renders through it,
# and on a headless machine the default (GLFW) backend only prints a warning.
os.environ.setdefault("MUJOCO_GL", "disable")

__version__ = "0.1.0"


def make_controller(name: str = "rcsmflc", *, dt_s: float, u_min: float, u_max: float,
                    u_initial: float = 0.0, **params: Any):
    """A controller of the registry, ready for your own loop.

    Parameters
    ----------
    name : str
        A registered controller: ``"rcsmflc"`` (the robust law, default), ``"rcsmflc-faithful"``,
        ``"pid"``, ``"smc"``, ``"smc-bl"``, ``"diagonal-flc"``, ``"smflc"``, ``"ilc"``,
        ``"rulebase"``, ``"none"``.
    dt_s : float
        Sample period, s: call :meth:`~rcsmflc.control.Controller.update` once per sample.
    u_min, u_max : float
        Actuator limits, plant-input units; every output lies within them.
    u_initial : float
        The input that holds your plant at rest where it starts (bumpless start).
    **params
        The law's parameters (its ``Params`` dataclass, e.g. ``n_subsets=9`` for RC-SMFLC,
        ``kp=0.05, ki=0.2`` for ``pid``); anything else is a one-line ConfigError naming it.

    Returns
    -------
    rcsmflc.control.Controller
        ``u = ctl.update(y, y_d)`` with the measured output ``y`` and the set-point ``y_d``
        (optionally ``yd_rate``, units/s, and ``saturation`` = +1/-1/0 for anti-windup);
        ``ctl.reset()`` starts it afresh.
    """
    from .control import make

    return make(name, params, dt_s, u_min, u_max, where=name, u_initial=u_initial)


def run(scenario: str | Path, controller: str | None = None,
        overrides: Mapping[str, Any] | Sequence[str] | None = None, seed: int | None = None,
        robot: str | Path | None = None, rrd: str | Path | None = None):
    """Run a scenario once and return its result, as ``rcsmflc run`` does.

    Parameters
    ----------
    scenario : str or Path
        A built-in name (``rcsmflc list``) or a ``.toml`` file.
    controller : str, optional
        The controller (the scenario's own by default; on the rover, the adaptive term).
    overrides : mapping or sequence of str, optional
        Scenario fields by dotted key, ``{"controller.n_subsets": 9}`` or ``["noise.velocity_std=0.02"]``
        (as ``--set``).
    seed : int, optional
        The scenario's seed (noise, random terrain).
    robot : str or Path, optional
        Rover scenarios: another robot, a shipped one's name (``"jackal_like"``, see
        ``rcsmflc robots``) or a path (``.urdf``, ``.xacro``, ``.xml``) taken from the
        working directory, as ``--robot`` is.
    rrd : str or Path, optional
        Also write the Rerun recording there; none is written without it.

    Returns
    -------
    rcsmflc.runs.trace.RunResult
        ``.summary``: the dict ``--json`` prints; ``.trace``: the samples as numpy arrays
        (``t_s``, ``y``, ``y_d``, ``u``, ``delta``, ``universe_lo``, ...).

    Raises
    ------
    rcsmflc.config.ConfigError
        Bad input, before anything runs (one line naming the field and what is allowed).
    """
    from .runs.runner import run as run_scenario  # it checks the law tables (runs.laws)
    from .runs.scenario import load, toml_literal

    if isinstance(overrides, Mapping):
        sets = [f"{k}={toml_literal(v)}" for k, v in overrides.items()]
    else:
        sets = list(overrides or ())
    path = None
    if rrd is not None:
        from .views import targets

        path = targets.check_path(rrd)
    scn = load(str(scenario), sets, controller, seed,
               None if robot is None else str(robot))
    result = run_scenario(scn, bodies=path is not None)
    if path is not None:
        from .views import recording

        recording.write([result], path)
    return result


__all__ = ["make_controller", "run", "__version__"]
