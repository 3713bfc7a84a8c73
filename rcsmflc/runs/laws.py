"""A scenario's law tables read against the controller registry, where the run is built.

A scenario file is data: ``[controller]`` names the law (``name``) and holds its parameters,
the RC-SMFLC laws' flat in the table, every other law's in its own sub-table
(``[controller.pid]``); ``[heading]`` holds the heading loop's own keys and, the same way, its
adaptive term's.  What those keys mean only the laws know, so they are checked here, against
the registry of :mod:`rcsmflc.control`, before a run is built: :func:`check` (called by
:func:`rcsmflc.runs.runner.run` and by whoever validates before running).
"""

from __future__ import annotations

from ..config import ConfigError, build, show, warn
from ..control import base as controllers
from ..control.baselines import PIDParams
from ..control.heading import HeadingParams
from ..control.rc_params import RCParams
from .scenario import DISCRETE_PLANTS, Scenario
from .scenario import load as load_data

#: the laws that read their parameters flat in the table
RC_FAMILY = ("rcsmflc", "rcsmflc-faithful")
_RC_KEYS = frozenset(RCParams.__dataclass_fields__)
_HEADING_KEYS = frozenset(HeadingParams.__dataclass_fields__)


def check(scn: Scenario) -> Scenario:
    """Validate every law table of ``scn`` (ConfigError naming the field); returns ``scn``."""
    _check_table(scn.controller)
    _check_table(scn.heading, "heading", "controller", _HEADING_KEYS)
    heading_loop(scn)  # the loop's own keys
    if scn.plant in DISCRETE_PLANTS:
        name = scn.controller_name
        params = build(controllers.get(name).Params, params_of(scn), where(name))
        scn.check_samples(getattr(params, "trials", 1), name)  # iterative learning repeats
    return scn


def params_of(scn: Scenario, name: str | None = None) -> dict:
    """Raw parameters of law ``name`` (default: the scenario's controller), a ``pid``'s with
    its default tuning (:func:`pid_defaults`)."""
    name = name or scn.controller_name
    return _with_defaults(law_params(scn.controller, name), scn, name, where(name))


def heading_loop(scn: Scenario) -> HeadingParams:
    """The heading loop's own parameters (``[heading]`` less its adaptive term's)."""
    return build(HeadingParams, {k: v for k, v in scn.heading.items() if k in _HEADING_KEYS},
                 "heading")


def heading_params(scn: Scenario) -> dict:
    """Raw parameters of the heading loop's adaptive term, a ``pid``'s with its default
    tuning (:func:`pid_defaults`)."""
    name = heading_loop(scn).controller
    return _with_defaults(law_params(scn.heading, name), scn, name, where(name, "heading"))


#: the gains of a ``pid`` whose presence makes its tuning the user's own
PID_GAINS = ("kp", "ki", "kd")


def pid_defaults(raw: dict, plant: str, table: str) -> dict:
    """A ``pid``'s raw parameters with the default tuning where the user chose none.

    Without ``kp``, ``ki``, ``kd`` and ``tuning`` the rover's PI is critically damped from
    the robot's own m_eff (``tuning = "critical-damping"``, as the shipped rover scenarios
    set it; :meth:`rcsmflc.control.baselines.PIDParams.critically_damped`): the rule needs
    nothing but the model, which every rover run has.  Gains given keep ``"manual"``.  On
    a discrete plant (welding, lti) no rule of that kind exists: the gains stay the
    placeholder defaults and one warning line says they are untuned and how to tune them,
    as it does on the rover for ``tuning = "manual"`` without gains.  (Least IAE, the
    shipped welding gains' rule, costs about 220 runs of the scenario, silently, per run and
    per sweep task, and would re-tune the PI for every plant of a sweep: asked for with
    ``python tools/tune_pi.py --scenario FILE``, its gains then written in the file.)

    Parameters
    ----------
    raw : dict
        The parameters as the scenario gives them (``[controller.pid]`` or
        ``[heading.pid]``).
    plant : str
        The scenario's plant.
    table : str
        Where they are, for the warning (``controller.pid``).
    """
    resolved = _pid_rule(raw, plant)
    if pid_untuned(resolved):
        d = PIDParams()
        warn(f"{table}: no gains given (kp, ki, kd), the PID runs untuned (kp {d.kp:g}, "
             f"ki {d.ki:g}, kd {d.kd:g}); give them in [{table}]"
             + (" or leave out tuning for critical damping" if plant == "rover" else
                " (least-IAE gains on this scenario: python tools/tune_pi.py --scenario "
                "FILE)"))
    return resolved


def _pid_rule(raw: dict, plant: str) -> dict:
    """The default tuning rule alone: a rover ``pid`` with no gain and no ``tuning`` is
    critically damped; anything else is as given."""
    if plant == "rover" and "tuning" not in raw and not any(k in raw for k in PID_GAINS):
        return {**raw, "tuning": "critical-damping"}
    return raw


def pid_tuned(scn: Scenario, table: str = "controller") -> bool:
    """Whether ``scn``'s ``pid`` (of ``[controller]``, or ``table = "heading"``) runs tuned
    gains: given ones, or on the rover the critical-damping rule (:func:`pid_defaults`);
    False for the untuned placeholders.  Prints nothing (``compare`` and ``plot`` ask it
    for the controllers they run by default: both run the same PID, or neither does)."""
    section = scn.controller if table == "controller" else scn.heading
    return not pid_untuned(_pid_rule(law_params(section, "pid"), scn.plant))


def pid_untuned(params: dict) -> bool:
    """Whether a ``pid``'s resolved raw parameters (:func:`params_of`) are the untuned
    placeholder gains: no gain given and no tuning rule."""
    return (not any(k in params for k in PID_GAINS)
            and params.get("tuning", "manual") == "manual")


def _with_defaults(raw: dict, scn: Scenario, name: str, table: str) -> dict:
    return pid_defaults(raw, scn.plant, table) if name == "pid" else raw


def law_params(section: dict, name: str) -> dict:
    """Raw parameters of law ``name`` in a ``[controller]``-like table: the RC-SMFLC laws'
    flat in the table, the others' in their sub-table."""
    if name in RC_FAMILY:
        return {k: v for k, v in section.items() if k in _RC_KEYS}
    return dict(section.get(name, {}))


def where(name: str, table: str = "controller") -> str:
    """Where law ``name``'s parameters are: the table itself (``[controller]`` or
    ``[heading]``) for the RC-SMFLC laws, their own sub-table for the others."""
    return table if name in RC_FAMILY else f"{table}.{name}"


def _check_table(section: dict, table: str = "controller", name_key: str = "name",
                 own: frozenset[str] = frozenset()) -> None:
    """Validate every key of a law table (``[controller]``, or ``[heading]`` with its ``own``
    keys besides): RC parameters flat, baselines as sub-tables."""
    if not isinstance(section, dict):
        raise ConfigError(f"{table}: expected a table")
    names = controllers.names()
    name = section.get(name_key, "rcsmflc")
    if not isinstance(name, str):
        raise ConfigError(f"{table}.{name_key}: expected a string, got {show(name)}")
    if name not in names:
        raise ConfigError(f"{table}.{name_key}: unknown controller {name!r} (allowed: "
                          f"{', '.join(names)})")
    allowed = {name_key} | own | _RC_KEYS | set(names)
    for key, value in section.items():
        if key not in allowed:
            listed = (', '.join(sorted(allowed)) if not own else
                      f"{', '.join(sorted({name_key} | own))}, the RC-SMFLC parameters as in "
                      f"[controller], or a [{table}.<controller>] table")
            raise ConfigError(f"unknown key {table}.{key} (allowed: {listed})")
        if key in RC_FAMILY:
            # both laws read the flat keys (law_params): a sub-table would be ignored
            raise ConfigError(f"{table}.{key}: the RC-SMFLC laws take their parameters "
                              f"directly in [{table}] (e.g. {table}.n_subsets), not in a "
                              f"[{table}.{key}] table")
        if key in names:
            build(controllers.get(key).Params, value, f"{table}.{key}")
    build(RCParams, {k: v for k, v in section.items() if k in _RC_KEYS}, table)


def load(*args, **kwargs) -> Scenario:
    """:func:`rcsmflc.runs.scenario.load` with the law tables checked too (:func:`check`):
    for whoever validates a scenario before running it (the command line, a sweep's spec)."""
    return check(load_data(*args, **kwargs))
