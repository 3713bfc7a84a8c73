"""A regular install (a wheel, ``pip install PATH``) carries the scenarios and the robot models.

The wheel is built from a copy of the working tree (so no ``build/`` is left in the checkout,
nor a stale one read), installed with ``--no-deps`` into a fresh venv that sees this
environment's third-party packages through a ``.pth`` line naming its site-packages (a plain
path line: the ``.pth`` files there, the editable finder of this checkout among them, are not
processed), and the command line is run from an empty folder.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
#: the three terrain segments at 5 m: the rover run takes a few seconds of physics
SHORT = [f"--set=terrain.segments.{i}.length_m=5" for i in range(3)]
JUNK = shutil.ignore_patterns("__pycache__", "*.pyc", ".*", "*~")


def _run(cmd, cwd, timeout=120):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    out = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True,
                         timeout=timeout)
    assert out.returncode == 0, f"{cmd}: exit {out.returncode}\n{out.stdout}\n{out.stderr}"
    return out.stdout


def _files(folder: Path) -> set[str]:
    """The files under ``folder`` as posix paths relative to it, without the JUNK patterns."""
    keep = set()
    for p in folder.rglob("*"):
        rel = p.relative_to(folder)
        if p.is_file() and not any(JUNK(str(p.parent), [part]) for part in rel.parts):
            keep.add(rel.as_posix())
    return keep


def _build_wheel(tmp: Path) -> Path:
    """The wheel of a copy of the working tree: its top-level files and package-dir folders."""
    src = tmp / "src"
    src.mkdir()
    for p in REPO.iterdir():
        if p.is_file() and not p.name.startswith("."):
            shutil.copy2(p, src / p.name)
    package_dir = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    for folder in set(package_dir["tool"]["setuptools"]["package-dir"].values()):
        shutil.copytree(REPO / folder, src / folder, ignore=JUNK)
    # setuptools >= 70.1 builds wheels itself; an older one (3.11's venv has 65) needs the
    # `wheel` package, so let pip fetch a current setuptools into an isolated build instead
    try:
        from importlib.metadata import version
        major, minor = (int(x) for x in version("setuptools").split(".")[:2])
        isolation = [] if (major, minor) < (70, 1) else ["--no-build-isolation"]
    except Exception:
        isolation = []
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", *isolation, "-w", tmp / "dist",
          src], cwd=tmp, timeout=300)
    (wheel,) = (tmp / "dist").glob("rcsmflc-*.whl")
    return wheel


@pytest.mark.slow
def test_an_installed_wheel_runs_the_shipped_scenarios_and_robots_from_an_empty_folder(tmp_path):
    """Installed from the wheel (which carries the Apache-2.0 LICENSE) into a fresh venv,
    rcsmflc finds every shipped scenario, robot, mesh and rule base inside the installed
    package: `rcsmflc list` lists them and runs of the
    rover (MJCF, and a URDF with a package:// mesh), welding and the rule base succeed from an
    empty folder, writing only the recording asked for."""
    wheel = _build_wheel(tmp_path)

    # the wheel holds every module of rcsmflc/ and every file of scenarios/ and models/
    names = set(zipfile.ZipFile(wheel).namelist())
    src = tmp_path / "src"
    expected = {f"rcsmflc/{f}" for f in _files(src / "rcsmflc")}
    expected |= {f"rcsmflc/_shipped/{d}/{f}" for d in ("scenarios", "models") for f in _files(src / d)}
    assert expected - names == set()
    # the licence the metadata declares travels with the code (PEP 639's place, or the older one)
    licences = [n for n in names if n.endswith("/LICENSE") and ".dist-info/" in n]
    assert licences, sorted(n for n in names if ".dist-info/" in n)
    with zipfile.ZipFile(wheel) as zf:
        assert "Apache License" in zf.read(licences[0]).decode()

    venv = tmp_path / "fresh"
    _run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=tmp_path)
    python = venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    rcsmflc = venv / ("Scripts/rcsmflc.exe" if os.name == "nt" else "bin/rcsmflc")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps", "--no-index",
          wheel], cwd=tmp_path)
    # after the install (pip must not see this environment's rcsmflc): the dependencies
    fresh_site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                           cwd=tmp_path).strip())
    ours = dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib"))
    (fresh_site / "zz_rcsmflc_test_deps.pth").write_text("".join(f"{p}\n" for p in ours))

    empty = tmp_path / "empty"
    empty.mkdir()
    where = _run([python, "-c", "import rcsmflc, rcsmflc.resources as r; "
                  "print(rcsmflc.__file__); print(r.ROOT)"], cwd=empty).split("\n")
    module, root = Path(where[0]).resolve(), Path(where[1]).resolve()
    assert module.is_relative_to(fresh_site.resolve()), module
    assert root == fresh_site.resolve() / "rcsmflc" / "_shipped"

    listed = {line.split()[0] for line in _run([rcsmflc, "list"], cwd=empty).splitlines() if line}
    assert {"rover-uphill", "welding-step"} <= listed
    assert listed == {p.stem for p in (src / "scenarios").glob("*.toml")}

    rover = json.loads(_run([rcsmflc, "run", "rover-uphill", *SHORT, "--json", "--rrd", "out.rrd"],
                            cwd=empty))
    assert rover["robot"] == "models/rover.xml" and (root / rover["robot"]).is_file()
    assert rover["distance_m"] == pytest.approx(15, abs=0.5)
    assert (empty / "out.rrd").stat().st_size > 0

    husky = root / "models" / "husky_like.urdf"  # its wheels are package://rcsmflc_models meshes
    urdf = json.loads(_run([rcsmflc, "run", "rover-uphill", *SHORT, "--robot", husky,
                            "--set=speed.target_mps=0.8", "--json", "--no-rrd"], cwd=empty))
    assert urdf["robot"] == str(husky) and urdf["converged"]

    welding = json.loads(_run([rcsmflc, "run", "welding-step", "--json", "--no-rrd"], cwd=empty))
    assert welding["scenario"] == "welding-step" and welding["converged"]

    rules = root / "scenarios" / "rules" / "welding-step-rcsmflc.toml"
    rulebase = json.loads(_run([rcsmflc, "run", "welding-step", "--controller", "rulebase",
                                f"--set=controller.rulebase.file={rules}", "--json", "--no-rrd"],
                               cwd=empty))
    assert rulebase["controller"] == "rulebase" and rulebase["converged"]

    assert sorted(os.listdir(empty)) == ["out.rrd"]
