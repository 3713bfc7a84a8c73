"""The golden check's cheap part in the suite: moving or speeding up code moves no result.

``tools/golden.py`` keeps every shipped scenario's ``--json`` under every controller and the
shipped sweeps (tests/golden/); the whole check (rover scenarios and sweeps, about 3.5 min) is
run by hand before and after a change (``python tools/golden.py --check``).  Here the welding
scenarios under every controller, about 80 runs of the real command line, are compared to a
relative tolerance of 1e-9: the laws and the discrete plants are plain Python floats, the
metrics numpy sums, which differ between machines in the last digits only.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_every_welding_scenario_under_every_controller_is_the_golden_copy():
    """Every welding scenario's --json under each of the registered controllers equals the
    kept copy (rtol 1e-9), the refusals included."""
    out = subprocess.run([sys.executable, str(REPO / "tools" / "golden.py"), "--check",
                          "--only", "welding", "--no-sweeps", "--rtol", "1e-9"],
                         capture_output=True, text=True, cwd=REPO, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    assert " of 80 identical" in out.stdout, out.stdout
