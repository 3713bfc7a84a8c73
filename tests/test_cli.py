"""The command line: exit statuses, one-line errors for every bad input, the welding
figures, every controller on every welding scenario, and seeded reproducibility.

``rcsmflc run SCENARIO [--controller NAME] [--set KEY=VALUE ...] [--seed N] [--json]``:
exit 0 when the run completed, 2 for bad input (one line on stderr naming the field, no
traceback, nothing on stdout), 1 when the run failed.
"""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from conftest import required_overrides

from rcsmflc.control import base as controllers

STEP_SCENARIO = "welding-step"
STEP_SIZE = 50.0  # the welding-step set-point change, 0 -> 50 K/s
RAMP_SCENARIOS = ["welding-ramp-up", "welding-ramp-down"]


def numbers(node, path="$"):
    """Every number in a JSON tree as ``(path, value)``."""
    if isinstance(node, bool):
        return
    if isinstance(node, (int, float)):
        yield path, node
    elif isinstance(node, dict):
        for k, v in node.items():
            yield from numbers(v, f"{path}.{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from numbers(v, f"{path}[{i}]")


# -- end to end, in a subprocess --------------------------------------------------------------
def test_subprocess_run_json_exits_0_with_one_json_object(run_cli):
    """`python -m rcsmflc.cli run welding-step --json` exits 0 and prints one JSON object."""
    proc = run_cli(["run", STEP_SCENARIO, "--json"])
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    summary = json.loads(lines[0])
    assert summary["scenario"] == STEP_SCENARIO
    assert "Traceback" not in proc.stderr


def test_subprocess_run_table_exits_0(run_cli):
    """`rcsmflc run welding-step` (no --json) exits 0 and prints the per-phase table."""
    proc = run_cli(["run", STEP_SCENARIO])
    assert proc.returncode == 0, proc.stderr
    assert STEP_SCENARIO in proc.stdout and "final|e|" in proc.stdout


@pytest.mark.parametrize(
    "args,field",
    [
        (["run", "no-such-scenario"], "scenario"),
        (["run", STEP_SCENARIO, "--controller", "nope"], "controller.name"),
        (["run", STEP_SCENARIO, "--set", "controller.n_subsets=1"], "n_subsets"),
        (["run", STEP_SCENARIO, "--set", "controller.u0=nan"], "controller.u0"),
        (["run"], "scenario"),  # argparse: missing positional
    ],
)
def test_subprocess_bad_input_exits_2_with_one_line(run_cli, args, field):
    """Bad input in a real process: exit 2, empty stdout, one stderr line naming the field,
    no traceback."""
    proc = run_cli(args)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert proc.stdout == ""
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert field in lines[0]


def test_list_names_the_builtin_scenarios(cli):
    """`rcsmflc list` exits 0 and prints one line per built-in scenario, welding-step among them."""
    from rcsmflc.runs import scenario as scenarios

    rc, out, _ = cli(["list"])
    assert rc == 0
    assert len(out.strip().splitlines()) == len(scenarios.builtin())
    assert any(ln.startswith(STEP_SCENARIO) for ln in out.splitlines())


# -- every bad input, in-process ----------------------------------------------------------------
BAD_SETS = [
    ("controller.bogus=1", "controller.bogus"),
    ("welding.bogus=1", "welding.bogus"),
    ('controller.n_subsets="seven"', "controller.n_subsets"),
    ("controller.n_subsets=seven", "controller.n_subsets"),
    ("controller.n_subsets=1", "controller.n_subsets"),
    ("welding.u_min=20", "welding.u_min"),
    ("phases.0.duration_s=0", "duration_s"),
    ("phases.0.duration_s=-2.5", "duration_s"),
    ("welding.sample_period_s=-1", "welding.sample_period_s"),
    ("welding.sample_period_s=0", "welding.sample_period_s"),
    ("controller.u0=nan", "controller.u0"),
    ("controller.u0=inf", "controller.u0"),
    ("controller.u0=-inf", "controller.u0"),
    ("welding.noise_std=-1", "welding.noise_std"),
    ("controller.shape=square", "controller.shape"),
    ("controller.pid.kp=nan", "controller.pid.kp"),
    ("phases.9.end=1", "phases.9"),
]


def assert_bad_input(rc: int, out: str, err: str, field: str) -> None:
    assert rc == 2, (rc, err)
    assert out == ""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert field in lines[0], lines[0]


@pytest.mark.parametrize("assignment,field", BAD_SETS, ids=[a for a, _ in BAD_SETS])
def test_bad_set_override_exits_2_naming_the_field(cli, assignment, field):
    """A bad `--set KEY=VALUE` (unknown key, wrong type, out of range, NaN/inf) exits 2 with
    one stderr line naming the field and nothing on stdout."""
    assert_bad_input(*cli(["run", STEP_SCENARIO, "--set", assignment, "--json"]), field)


def test_unknown_scenario_exits_2(cli):
    """An unknown scenario name exits 2 with one line naming `scenario`."""
    assert_bad_input(*cli(["run", "no-such-scenario", "--json"]), "scenario")


def test_unknown_controller_exits_2(cli):
    """`--controller nope` exits 2 with one line naming `controller.name`."""
    assert_bad_input(*cli(["run", STEP_SCENARIO, "--controller", "nope", "--json"]),
                     "controller.name")


def test_missing_toml_file_exits_2(cli, tmp_path):
    """A path to a .toml file that does not exist exits 2 with one line naming it."""
    path = tmp_path / "absent.toml"
    rc, out, err = cli(["run", str(path), "--json"])
    assert_bad_input(rc, out, err, "scenario")
    assert str(path) in err


def test_malformed_toml_file_exits_2(cli, tmp_path):
    """A file that is not valid TOML exits 2 with one line naming the file."""
    path = tmp_path / "broken.toml"
    path.write_text('plant = "welding"\n[welding\nu_min = 0\n', encoding="utf-8")
    rc, out, err = cli(["run", str(path), "--json"])
    assert_bad_input(rc, out, err, "scenario")
    assert str(path) in err


def test_unknown_key_in_file_exits_2(cli, tmp_path):
    """An unknown key in a scenario file exits 2 with one line naming the dotted key."""
    path = tmp_path / "unknown-key.toml"
    path.write_text('plant = "welding"\n[welding]\nbogus = 1\n[[phases]]\nend = 5.0\n',
                    encoding="utf-8")
    assert_bad_input(*cli(["run", str(path), "--json"]), "welding.bogus")


def test_wrong_type_in_file_exits_2(cli, tmp_path):
    """A string where a number belongs, in a file, exits 2 naming the field."""
    path = tmp_path / "wrong-type.toml"
    path.write_text('plant = "welding"\n[welding]\nu_max = "ten"\n[[phases]]\nend = 5.0\n',
                    encoding="utf-8")
    assert_bad_input(*cli(["run", str(path), "--json"]), "welding.u_max")


def test_bad_seed_exits_2(cli):
    """`--seed abc` exits 2 with one line naming --seed."""
    assert_bad_input(*cli(["run", STEP_SCENARIO, "--seed", "abc"]), "--seed")


def test_valid_toml_file_path_runs(cli, tmp_path):
    """A well-formed scenario file given by path runs and exits 0."""
    path = tmp_path / "mini.toml"
    path.write_text('plant = "welding"\n[[phases]]\nname = "hold"\nduration_s = 2.0\n'
                    'start = 10.0\nend = 10.0\n', encoding="utf-8")
    rc, out, err = cli(["run", str(path), "--json"])
    assert rc == 0, err
    assert json.loads(out)["phases"][0]["name"] == "hold"


# -- welding figures --------------------------------------------------------------------------
def test_welding_step_converges_within_1_percent(cli_json, scenario_phases):
    """welding-step with the default RC-SMFLC: converged, final |e| <= 1 % of the 50 K/s step."""
    from rcsmflc.runs import scenario as scenarios

    scn = scenarios.load(STEP_SCENARIO)
    _, _, start, end = scenario_phases(STEP_SCENARIO)[0]
    assert abs(end - scn.welding.y0) == STEP_SIZE
    summary = cli_json(STEP_SCENARIO)
    assert summary["converged"] is True
    for ph in summary["phases"]:
        assert ph["final_abs_error"] <= 0.01 * STEP_SIZE, ph


@pytest.mark.parametrize("name", RAMP_SCENARIOS)
def test_welding_ramp_final_error_within_1_percent_of_span(cli_json, scenario_phases, name):
    """Each ramp phase (start != end) of a welding ramp scenario, default RC-SMFLC: final |e|
    <= 1 % of the ramp's span (SPEC §5; measured 0.52 % and 0.57 %) and max |e| <= the span
    (no divergence)."""
    ramps = [(i, n, a, b) for i, n, a, b in scenario_phases(name) if a != b]
    assert ramps, f"{name} has no phase whose set-point changes"
    summary = cli_json(name)
    figures = []
    for i, phase_name, a, b in ramps:
        ph = summary["phases"][i]
        span = abs(b - a)
        figures.append((phase_name, span, ph["final_abs_error"], ph["max_abs_error"]))
    for phase_name, span, final, peak in figures:
        assert final <= 0.01 * span, (f"{name}/{phase_name}: final |e| {final:.4g} > 1 % of "
                                      f"span {span:g} (= {0.01 * span:.4g}); all: {figures}")
        assert peak <= span, (f"{name}/{phase_name}: max |e| {peak:.4g} > span {span:g}; "
                              f"all: {figures}")


# -- every controller on every welding scenario -------------------------------------------------
def test_every_controller_runs_every_welding_scenario(cli_json, controller_name,
                                                      welding_scenario):
    """Every registered controller on every welding scenario: exit 0, every number finite."""
    sets = [a for o in required_overrides(controller_name) for a in ("--set", o)]
    summary = cli_json(welding_scenario, "--controller", controller_name, *sets)
    assert summary["controller"] == controller_name
    bad = [(p, v) for p, v in numbers(summary)
           if p not in ("$.wall_time_s", "$.real_time_factor") and not math.isfinite(v)]
    assert not bad, bad
    for ph in summary["phases"]:
        for key in ("iae", "ise", "itae", "max_abs_error", "final_abs_error", "control_tv"):
            assert math.isfinite(ph[key]), (key, ph[key])


def test_controller_names_include_the_default():
    """The default controller of welding-step is registered."""
    assert "rcsmflc" in controllers.names()


# -- reproducibility ------------------------------------------------------------------------------
VOLATILE = ("wall_time_s", "real_time_factor")
NOISY = ("--set", "welding.noise_std=0.5")


def stable(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in VOLATILE}


def test_same_seed_gives_the_same_json(cli_json):
    """Same scenario, noise 0.5 and --seed 3 twice: identical JSON but for wall time and RTF."""
    a = cli_json(STEP_SCENARIO, *NOISY, "--seed", "3")
    b = cli_json(STEP_SCENARIO, *NOISY, "--seed", "3")
    assert a["seed"] == 3
    assert stable(a) == stable(b)


def test_different_seed_gives_different_figures_with_noise(cli_json):
    """With noise on, --seed 3 and --seed 4 give different per-phase figures."""
    a = cli_json(STEP_SCENARIO, *NOISY, "--seed", "3")
    b = cli_json(STEP_SCENARIO, *NOISY, "--seed", "4")
    assert a["phases"] != b["phases"]
    assert a["phases"][0]["iae"] != b["phases"][0]["iae"]


def assert_rrd_complete(path: Path) -> None:
    """`rerun rrd verify` accepts the file (footer and manifest written)."""
    proc = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify",
                           str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr


# -- recording targets: checked before anything runs ---------------------------------------------
def listener() -> socket.socket:
    """A plain TCP socket listening on a free port of 127.0.0.1 (it never answers)."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen()
    return s


@pytest.mark.parametrize("addr", ["99999", "0", "rerun+http://127.0.0.1:70000/proxy",
                                  "rerun+http://127.0.0.1:abc/proxy"])
def test_connect_to_an_impossible_port_exits_2_naming_connect(cli, tmp_path, addr):
    """`--connect` with a port outside 1..65535 (bare or in a URL, or not a number) is bad
    input: exit 2, one line naming --connect, nothing run or written."""
    rc, out, err = cli(["run", STEP_SCENARIO, "--connect", addr])
    assert_bad_input(rc, out, err, "--connect")
    assert "1..65535" in err or "not a number" in err
    assert list(tmp_path.iterdir()) == []


def test_connect_to_a_listener_that_is_not_rerun_exits_2_at_once(cli, tmp_path):
    """`--connect PORT` where a plain TCP listener (not a gRPC server) holds the port: exit 2
    within the probe's second, one line naming --connect, nothing run or written."""
    with listener() as s:
        t0 = time.monotonic()
        rc, out, err = cli(["run", STEP_SCENARIO, "--connect", str(s.getsockname()[1])])
    assert time.monotonic() - t0 < 5.0
    assert_bad_input(rc, out, err, "--connect")
    assert "not a Rerun viewer" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("flag", ["--web-port", "--grpc-port"])
def test_serve_on_a_taken_port_exits_2_before_the_run(cli, tmp_path, flag):
    """`--serve` with its web or gRPC port held by another listener: exit 2 before the run,
    one line naming the flag (no table printed, nothing written)."""
    other = "--grpc-port" if flag == "--web-port" else "--web-port"
    with listener() as s, listener() as free:
        free_port = str(free.getsockname()[1])
        free.close()  # a port known to be free, so that only `flag` can fail
        rc, out, err = cli(["run", STEP_SCENARIO, "--serve", flag, str(s.getsockname()[1]),
                            other, free_port])
    assert_bad_input(rc, out, err, flag)
    assert list(tmp_path.iterdir()) == []


def test_a_viewer_that_stops_reading_is_given_up_on_with_a_warning(run_cli, tmp_path):
    """`--connect` to a server that answers the HTTP/2 handshake and then reads nothing more:
    the run still ends (exit 0, its table printed) after the live send's bound, with one
    warning line, and the --rrd file complete."""
    from rcsmflc.views.recording import LIVE_TIMEOUT_S

    server = listener()

    def answer_the_handshake_only() -> None:
        conns = []
        while True:
            try:
                conn, _ = server.accept()
            except OSError:  # closed by the test
                return
            conns.append(conn)
            conn.sendall(bytes([0, 0, 0, 4, 0, 0, 0, 0, 0]))  # an empty SETTINGS frame

    threading.Thread(target=answer_the_handshake_only, daemon=True).start()
    t0 = time.monotonic()
    try:
        proc = run_cli(["run", STEP_SCENARIO, "--rrd", "x.rrd", "--quiet",
                        "--connect", str(server.getsockname()[1])])
    finally:
        server.close()
    assert time.monotonic() - t0 < LIVE_TIMEOUT_S + 10.0
    assert proc.returncode == 0, proc.stderr
    assert "final|e|" in proc.stdout
    assert proc.stderr.count("\n") == 1 and "warning: live viewer" in proc.stderr, proc.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["x.rrd"]
    assert_rrd_complete(tmp_path / "x.rrd")


def test_an_unwritable_default_recording_names_it_and_the_ways_around(cli, tmp_path):
    """No --rrd and the default folder unusable (here `recordings` is a plain file): exit 2,
    one line naming the default path and suggesting --rrd PATH or --no-rrd."""
    (tmp_path / "recordings").write_text("not a folder")
    rc, out, err = cli(["run", STEP_SCENARIO])
    assert_bad_input(rc, out, err, "--rrd")
    assert "recordings/welding-step-rcsmflc.rrd" in err
    assert "--rrd PATH" in err and "--no-rrd" in err


# -- signals and a closed stdout, in a real process ---------------------------------------------
def cli_process(args: list[str], cwd) -> subprocess.Popen:
    """``python -m rcsmflc.cli ARGS...`` started in ``cwd``, stdout and stderr piped."""
    return subprocess.Popen([sys.executable, "-m", "rcsmflc.cli", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_sigterm_while_writing_exits_143_and_leaves_no_file(tmp_path):
    """SIGTERM while the recording is written (its hidden temporary file exists) is handled
    as Ctrl-C: exit 143, one line saying so, and neither the file nor the temporary file."""
    proc = cli_process(["run", "rover-uphill", "--rrd", "x.rrd", "--quiet"], tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not any(n.endswith(".tmp") for n in os.listdir(tmp_path)):
            assert proc.poll() is None and time.monotonic() < deadline, "no temporary file seen"
            time.sleep(0.001)
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 143, err
    assert err.strip().splitlines() == [
        "rcsmflc: terminated (SIGTERM) while writing the recording: no file written"]
    assert out == "" and os.listdir(tmp_path) == []


def test_ctrl_c_after_the_output_is_complete_leaves_the_exit_status_0(tmp_path):
    """SIGINT 20 ms after the last line of a complete run arrives, in the interpreter's
    shutdown (tens of ms with Rerun loaded): exit 0, not killed by the signal, nothing on
    stderr."""
    proc = cli_process(["run", STEP_SCENARIO, "--rrd", "x.rrd", "--json"], tmp_path)
    try:
        line = proc.stdout.readline()
        time.sleep(0.02)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert json.loads(line)["scenario"] == STEP_SCENARIO
    assert proc.returncode == 0, (proc.returncode, err)
    assert err == "" and out == ""


def test_a_closed_stdout_exits_141_silently(tmp_path):
    """stdout closed before the table is printed (as by `| head -1`): exit 141 (128 +
    SIGPIPE), nothing on stderr, the recording written."""
    proc = cli_process(["run", STEP_SCENARIO, "--rrd", "x.rrd"], tmp_path)
    proc.stdout.close()
    try:
        err = proc.stderr.read()
        proc.wait(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 141, err
    assert err == ""
    assert os.listdir(tmp_path) == ["x.rrd"]


@pytest.fixture
def full_disk(tmp_path):
    """A 64 KB tmpfs mounted in tmp_path (root only; skipped elsewhere), unmounted after."""
    mnt = tmp_path / "full"
    mnt.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs",
                                            str(mnt)], capture_output=True).returncode != 0:
        pytest.skip("mounting a small tmpfs needs root")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", str(mnt)], check=True)


def test_a_full_disk_is_one_line_naming_the_cause_and_leaves_no_file(full_disk):
    """A recording that does not fit on its file system: exit 1, one stderr line (no log
    lines of Rerun's own, no colour codes) that names the OS's reason, and no file at all."""
    proc = cli_process(["run", STEP_SCENARIO, "--rrd", str(full_disk / "x.rrd"), "--quiet"],
                       full_disk.parent)
    try:  # Rerun's flush and clean-up of a dead file sink could wait forever (1 in 5)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 1, err
    assert err.count("\n") == 1 and "\x1b" not in err, err
    assert err.startswith("rcsmflc: error:") and "No space left on device" in err
    assert os.listdir(full_disk) == []


def test_ctrl_c_while_sending_to_a_live_viewer_keeps_the_complete_file(tmp_path):
    """Ctrl-C while the recording goes to a viewer that reads nothing (the file is written
    first): exit 130, one line saying so and naming the file, which is complete."""
    with listener() as server:
        def answer_the_handshake_only() -> None:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            conn.sendall(bytes([0, 0, 0, 4, 0, 0, 0, 0, 0]))  # an empty SETTINGS frame
            time.sleep(60)

        threading.Thread(target=answer_the_handshake_only, daemon=True).start()
        proc = cli_process(["run", STEP_SCENARIO, "--rrd", "x.rrd", "--quiet",
                            "--connect", str(server.getsockname()[1])], tmp_path)
        try:
            deadline = time.monotonic() + 30
            while not (tmp_path / "x.rrd").exists():  # the file is written before the send
                assert proc.poll() is None and time.monotonic() < deadline
                time.sleep(0.01)
            time.sleep(0.5)
            proc.send_signal(signal.SIGINT)
            out, err = proc.communicate(timeout=30)
        finally:
            proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == [
        "rcsmflc: interrupted while sending to the live viewer; recording: x.rrd"]
    assert os.listdir(tmp_path) == ["x.rrd"] and out == ""
    assert_rrd_complete(tmp_path / "x.rrd")


def test_a_web_port_taken_during_the_run_is_one_line_naming_it_and_the_file(tmp_path):
    """`--serve` whose web port is taken after the check (while the file is written): exit
    1, one line naming --web-port and the recording, which is complete."""
    with listener() as grpc, listener() as web:
        ports = [str(grpc.getsockname()[1]), str(web.getsockname()[1])]
    proc = cli_process(["run", "rover-uphill", "--rrd", "x.rrd", "--quiet", "--serve",
                        "--grpc-port", ports[0], "--web-port", ports[1]], tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not any(n.endswith(".tmp") for n in os.listdir(tmp_path)):  # checked, running
            assert proc.poll() is None and time.monotonic() < deadline, "no temporary file seen"
            time.sleep(0.001)
        with socket.socket() as taker:
            taker.bind(("127.0.0.1", int(ports[1])))
            taker.listen()
            out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 1, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--web-port" in lines[0] and "recording: x.rrd" in lines[0], err
    assert "internal error" not in err
    assert_rrd_complete(tmp_path / "x.rrd")
