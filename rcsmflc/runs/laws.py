"""A scenario's law tables read against the controller registry, where the run is built.

A scenario file is data: ``[controller]`` names the law (``name``) and holds its parameters,
the RC-SMFLC laws' flat in the table, every other law's in its own sub-table
(``[controller.pid]``); ``[heading]`` holds the heading loop's own keys and, the same way, its
adaptive term's.  What those keys mean only the laws know, so they are checked here, against
the registry of :mod:`rcsmflc.control`, before a run is built: :func:`check` (called by
:func:`rcsmflc.runs.runner.run` and by whoever validates before running).
"""

from __future__ import annotations

from ..config import ConfigError, build, show
from ..control import base as controllers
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
    """Raw parameters of law ``name`` (default: the scenario's controller)."""
    return law_params(scn.controller, name or scn.controller_name)


def heading_loop(scn: Scenario) -> HeadingParams:
    """The heading loop's own parameters (``[heading]`` less its adaptive term's)."""
    return build(HeadingParams, {k: v for k, v in scn.heading.items() if k in _HEADING_KEYS},
                 "heading")


def heading_params(scn: Scenario) -> dict:
    """Raw parameters of the heading loop's adaptive term."""
    return law_params(scn.heading, heading_loop(scn).controller)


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
