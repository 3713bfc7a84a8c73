"""A recording written by a second process that imported Rerun while the run stepped.

Importing Rerun takes about 0.35 s (its blueprint and archetype modules), a quarter of
``rcsmflc run rover-uphill``.  Where the machine has a second core, ``rcsmflc run`` and
``rcsmflc compare`` writing a rover run's file start this process (:class:`Writer`) before
the run: it imports :mod:`rcsmflc.views.recording` beside the physics, then waits for the
results (pickled over its stdin: 8 MB and about 30 ms for rover-uphill) and writes them with
:func:`rcsmflc.views.recording.write`, the same function the command calls in its own
process otherwise (one core, a live viewer, ``rcsmflc extract``, Rerun imported already, a
discrete plant's run: tens of ms, shorter than this process's start).  The file is the
same: a hidden temporary file renamed once complete.

The process runs in its own session, so a Ctrl-C at the terminal reaches only the command,
which decides what happens: a run stopped by it is still written (the samples so far), a
Ctrl-C or SIGTERM during the write stops this process with SIGTERM (it removes its
temporary file) and leaves no file.
"""

from __future__ import annotations

import importlib
import os
import pickle
import signal
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from .targets import RecordingError

#: the folder that holds the ``rcsmflc`` package: the process imports the same package,
#: wherever the command found it (a checkout on ``sys.path``, an install)
_ROOT = str(Path(__file__).resolve().parents[2])
#: the process's program: that folder first on its path unless it is on it already (an
#: install's site-packages is, and put first it would shadow the standard library), then
#: :func:`main` with the modules to preload
_BOOT = ("import sys\nroot = sys.argv[1]\nif root not in sys.path:\n    sys.path.insert(0, root)\n"
         "from rcsmflc.views.writer import main\nmain(sys.argv[2:])\n")
#: the process's exit statuses: the file complete at its path; stopped (SIGTERM) before
#: the file was; nothing to write (its input ended); the write raised RecordingError (its
#: text on stdout)
_WRITTEN, _STOPPED, _NOTHING, _REFUSED = 0, 1, 2, 3
#: seconds a stopped process gets to remove its temporary file before it is killed
_STOP_WAIT_S = 10.0


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class Writer:
    """The second process, started by :meth:`start`; :meth:`write` hands it the results,
    :meth:`close` tells it there is nothing to write."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self._proc = proc

    @classmethod
    def start(cls, preload: Sequence[str] = ()) -> Writer | None:
        """The process started, or None where it cannot help (one core) or cannot start
        (the command then writes in its own process).  ``preload``: modules the results
        will need unpickled, imported beside the run too (``mujoco`` for a rover run's
        model: 70 ms)."""
        if _cores() < 2 or not sys.executable:  # (no interpreter to start: embedded Python)
            return None
        try:
            proc = subprocess.Popen([sys.executable, "-c", _BOOT, _ROOT, *preload],
                                    stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                    start_new_session=True)
        except OSError:
            return None
        return cls(proc)

    def write(self, results: Sequence, path: Path, names: Sequence[str] | None = None) -> bool:
        """Write ``results`` to ``path`` (``names``: a comparison's) in the process; False
        where it could not take them (it had ended, they do not pickle): the caller writes
        them itself then, nothing having been written.

        Raises
        ------
        RecordingError
            The file could not be written (no file left at ``path``).
        KeyboardInterrupt
            Passed on once the process is stopped and ``path`` removed.
        """
        proc = self._proc
        try:
            try:
                job = pickle.dumps((list(results), path, names), protocol=pickle.HIGHEST_PROTOCOL)
                proc.stdin.write(job)
                proc.stdin.close()
            except (OSError, pickle.PicklingError, TypeError, AttributeError):
                self.close()
                return False
            said = proc.stdout.read()  # to its end: the process has ended
            status = self._wait(proc)
        except KeyboardInterrupt:
            self._stop(path)
            raise
        if status == _REFUSED:
            raise RecordingError(said.decode(errors="replace").strip())
        return status == _WRITTEN

    def close(self) -> None:
        """Nothing to write: the process ends (it reads the end of its input)."""
        self._wait(self._proc)

    def _stop(self, path: Path) -> None:
        """The write interrupted: the process stopped (a write it had begun removes its
        temporary file), and a file it had completed removed, as the command says none was
        written (only then: an older file at ``path`` is kept otherwise, as by the write in
        the command's own process)."""
        proc = self._proc
        if proc.poll() is None:
            proc.terminate()
        if self._wait(proc) == _WRITTEN:
            try:
                os.unlink(path)
            except OSError:
                pass

    @staticmethod
    def _wait(proc: subprocess.Popen) -> int:
        """The process's status once it has ended (its input closed first; killed after
        :data:`_STOP_WAIT_S`), its pipes closed."""
        try:
            proc.stdin.close()
        except OSError:  # a pipe it left unread: nothing more to say to it
            pass
        try:
            return proc.wait(timeout=_STOP_WAIT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            return proc.wait()
        finally:
            proc.stdout.close()


def _terminated(signum, frame) -> None:
    """SIGTERM: the write stops where it is (``recording.write`` removes its temporary file,
    then passes the KeyboardInterrupt on).  Once: a second cannot land in its handling."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise KeyboardInterrupt


def _serve(preload: Sequence[str]) -> int:
    """The process: Rerun and ``preload`` imported, one job read from stdin and written."""
    signal.signal(signal.SIGTERM, _terminated)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the command's to handle (see above)
    try:
        from . import recording  # the import this process is for

        for name in preload:
            importlib.import_module(name)
    except KeyboardInterrupt:
        return _STOPPED
    try:
        results, path, names = pickle.load(sys.stdin.buffer)
    except KeyboardInterrupt:
        return _STOPPED
    except (EOFError, pickle.UnpicklingError):
        return _NOTHING  # the command closed the pipe, or ended
    try:
        recording.write(results, path, None, names)
    except RecordingError as exc:
        sys.stdout.write(str(exc))
        return _REFUSED
    except KeyboardInterrupt:
        return _STOPPED
    return _WRITTEN


def main(preload: Sequence[str]) -> None:
    """The process's entry (:data:`_BOOT`): :func:`_serve`, then exit at once."""
    status = _STOPPED
    try:
        status = _serve(preload)
        sys.stdout.flush()
        sys.stderr.flush()
    except KeyboardInterrupt:
        # the stop handled after _serve's own steps (seen: a SIGTERM that arrived as its
        # input ended ran its handler only at the flush): no traceback, the status kept
        pass
    # not the interpreter's shutdown, which the command would wait for: 0.1 s with Rerun
    # loaded, and nothing is left to it (the file is closed and in place, or removed)
    os._exit(status)
