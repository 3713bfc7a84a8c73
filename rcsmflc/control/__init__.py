"""Everything that computes u: the fuzzy inference, the :class:`Controller` interface, the
laws, the hybrid PD + feedforward structure, the heading loop and rule bases.

This package imports numpy, the ground modules (:mod:`rcsmflc.config`) and itself only: it
knows no plant, no MuJoCo, no Rerun and no scenario file.  The laws are registered here, where
the package is assembled: adding a controller is one new file under ``control/`` (a
:class:`Controller` subclass with ``name`` and ``Params``) plus its class in
:data:`CONTROLLERS` below.

    >>> from rcsmflc.control import make
    >>> ctl = make("rcsmflc", {}, 0.01, 0.0, 10.0)
    >>> u = ctl.update(0.0, 50.0)
"""

from .base import Controller, get, make, names, parse_list, register
from .baselines import ILC, PID, SMC, SMFLC, DiagonalFLC, NoControl, SMCBoundaryLayer
from .rc_smflc import RCSMFLC, FaithfulRCSMFLC
from .rulebase import RuleBaseController

#: every controller by its registry name (``--controller NAME``, ``controller.name``)
CONTROLLERS = register(RCSMFLC, FaithfulRCSMFLC, PID, SMC, SMCBoundaryLayer, DiagonalFLC, SMFLC,
                       ILC, NoControl, RuleBaseController)

__all__ = ["CONTROLLERS", "Controller", "get", "make", "names", "parse_list"]
