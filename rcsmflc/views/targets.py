"""Where a recording goes: the ``.rrd`` file and the live viewers, checked before a run.

Nothing here imports Rerun (about 0.35 s), so a run without a recording (``--no-rrd``)
never pays for it; :mod:`rcsmflc.views.recording` writes to these targets after the run.
"""

from __future__ import annotations

import os
import re
import socket
import tempfile
import uuid
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlparse

from ..config import ConfigError

APP_ID = "rcsmflc"
#: default folder of recordings, relative to the working directory
RECORDINGS_DIR = Path("recordings")
DEFAULT_GRPC_PORT = 9876
DEFAULT_WEB_PORT = 9090
DEFAULT_CONNECT_URL = f"rerun+http://127.0.0.1:{DEFAULT_GRPC_PORT}/proxy"


class RecordingError(RuntimeError):
    """The recording could not be written (no file was left at the target).  Raised by
    :func:`rcsmflc.views.recording.write`; here, so the command catches it from the process
    that writes beside the run (:mod:`rcsmflc.views.writer`) without importing Rerun."""


def default_path(scenario: str, controller: str) -> Path:
    """``recordings/<scenario>-<controller>.rrd`` (relative to the working directory).

    A scenario's ``name`` can be any string: characters other than letters, digits and
    ``._-`` become ``_`` so the name stays one file in ``recordings/``.
    """
    def safe(text: str) -> str:
        return re.sub(r"[^A-Za-z0-9._-]", "_", text).strip(".") or "run"

    return RECORDINGS_DIR / f"{safe(scenario)}-{safe(controller)}.rrd"


def check_path(path: str | Path, default: bool = False) -> Path:
    """Validate a recording target before anything runs; ConfigError (field ``--rrd``) if not.

    The name must end in ``.rrd`` (the viewer picks its loader by extension) and must not
    be a directory; the nearest existing folder on its way must accept a new file, probed
    by creating and removing a temporary file there: the only test that holds for every
    user (root included) and file system.  Nothing is left behind; a missing folder is
    created by :func:`rcsmflc.views.recording.write`, once the run has something to write.
    ``default``: ``path`` is :func:`default_path`, which the user did not type, so an error
    names it and the two ways around it.
    """
    def fail(problem: str) -> ConfigError:
        if default:
            return ConfigError(f"--rrd: the default recording {path}: {problem}; "
                               f"choose a file with --rrd PATH, or none with --no-rrd")
        return ConfigError(f"--rrd: {problem}")

    p = Path(path)
    if not str(path).strip() or p.suffix != ".rrd" or p.name == ".rrd":
        raise fail(f"{str(path)!r} must be a file name ending in .rrd")
    return check_writable(p, fail)


def check_writable(p: Path, fail) -> Path:
    """``p`` is not a directory and the nearest existing folder on its way accepts a new
    file (probed by creating and removing a temporary file there); else ``fail(problem)``,
    the caller's ConfigError naming its field, is raised.  Shared by every output file the
    CLI checks before a run (recordings, plots)."""
    if p.is_dir():
        raise fail(f"{p} is a directory")
    folder = p.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise fail(f"{folder} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{p.name}.", suffix=".probe")
    except OSError as exc:
        raise fail(f"cannot write in {folder}: {exc.strerror}") from None
    os.close(fd)
    os.unlink(probe)
    return p


def check_port(flag: str, port: int) -> int:
    """A TCP port number (1..65535) given with ``flag``; ConfigError naming the flag if not."""
    if not 0 < port < 65536:
        raise ConfigError(f"{flag}: {port} is not a port (1..65535)")
    return port


def connect_url(addr: str | None) -> str:
    """``--connect [ADDR]``: a port or a ``rerun+http://HOST:PORT/proxy`` URL (ConfigError)."""
    if addr is None or addr == "":
        return DEFAULT_CONNECT_URL
    if addr.isdigit():
        return f"rerun+http://127.0.0.1:{check_port('--connect', int(addr))}/proxy"
    u = urlparse(addr)
    if u.scheme not in ("rerun", "rerun+http", "rerun+https") or u.path != "/proxy" or not u.hostname:
        raise ConfigError(f"--connect: {addr!r} must be a port or a URL like {DEFAULT_CONNECT_URL}")
    try:
        port = u.port  # urlparse checks the port only when asked: ValueError beyond 0..65535
    except ValueError:
        port = u.netloc.rpartition(":")[2]
        if not port.isdigit():
            raise ConfigError(f"--connect: {addr!r}: the port {port!r} is not a number") from None
        port = int(port)
    if port is not None:
        check_port("--connect", port)
    return addr


#: HTTP/2's client preface and an empty SETTINGS frame: a gRPC server (Rerun's viewer
#: included) answers them at once with a SETTINGS frame of its own
_H2_HELLO = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])


def _probe(url: str, timeout_s: float = 1.0) -> str | None:
    """Why ``url`` is no gRPC server (None if it is one): a port that accepts TCP is not
    enough, Rerun's client would wait forever on a listener that never answers."""
    u = urlparse(url)
    port = u.port or (443 if u.scheme == "rerun+https" else DEFAULT_GRPC_PORT)
    try:
        s = socket.create_connection((u.hostname, port), timeout=timeout_s)
    except OSError:
        return f"no Rerun viewer listens at {url} (start one with `rerun`)"
    not_rerun = f"something listens at {url} but it is not a Rerun viewer"
    with s:
        if u.scheme in ("rerun", "rerun+https"):
            return None  # TLS: no plain-text handshake to try; a listener will do
        try:
            s.sendall(_H2_HELLO)
            head = b""
            while len(head) < 9:
                chunk = s.recv(9 - len(head))
                if not chunk:
                    break
                head += chunk
        except TimeoutError:
            return f"{not_rerun} (no gRPC answer in {timeout_s:g} s)"
        except OSError as exc:
            return f"{not_rerun} ({exc.strerror or exc})"
    if len(head) < 9 or head[3] != 4:  # frame type 4: SETTINGS
        return f"{not_rerun} (no gRPC answer)"
    return None


def _check_bindable(flag: str, port: int) -> None:
    """``--serve`` binds ``port`` on every interface after the run: fail before it instead.

    SO_REUSEADDR as Rerun's servers set it (Rust's listeners do on Unix), so a port left in
    TIME_WAIT by an earlier run is usable, and only a live listener makes this fail.
    """
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("0.0.0.0", port))
        s.listen()
    except OSError as exc:
        raise ConfigError(f"{flag}: cannot serve on port {port}: {exc.strerror} "
                          f"(choose another with {flag} N)") from None
    finally:
        s.close()


@dataclass
class Viewers:
    """Live viewers to send a recording to, besides (or instead of) the file.

    ``spawn`` starts a native viewer on ``grpc_port``; ``connect`` is the URL of a running
    one; ``serve`` hosts a gRPC server on ``grpc_port`` and the web viewer on ``web_port``
    (the process then keeps serving until Ctrl-C, as Rerun's ``--serve`` does).
    """

    spawn: bool = False
    connect: str | None = None
    serve: bool = False
    grpc_port: int = DEFAULT_GRPC_PORT
    web_port: int = DEFAULT_WEB_PORT
    #: the live stream while serving (dropping it would shut the server down)
    live: object = None

    @property
    def any(self) -> bool:
        return self.spawn or self.connect is not None or self.serve

    def prepare(self) -> None:
        """Start or check the viewers before the run (ConfigError if one is unusable)."""
        if self.connect is not None:
            why = _probe(self.connect)
            if why is not None:
                raise ConfigError(f"--connect: {why}")
        if self.spawn:
            url = f"rerun+http://127.0.0.1:{self.grpc_port}/proxy"
            if _probe(url, 0.2) is not None:  # no viewer there yet: start one
                exe = _viewer_executable()
                if exe is None:
                    raise ConfigError("--spawn: no `rerun` viewer executable found")
                import rerun as rr  # only here: a run without viewers never imports it

                # a throw-away stream: rerun's spawn() needs one to be enabled
                tmp = rr.RecordingStream(APP_ID, recording_id=uuid.uuid4())
                rr.sinks.spawn(port=self.grpc_port, connect=False, recording=tmp,
                               executable_path=exe)
                if _probe(url) is not None:
                    raise ConfigError("--spawn: the Rerun viewer did not start (no display?); "
                                      "use --serve for the web viewer or open the file later")
            self.connect = url
        if self.serve:
            if self.web_port == self.grpc_port:
                raise ConfigError(f"--web-port: {self.web_port} is the --grpc-port too; "
                                  f"the two servers need two ports")
            _check_bindable("--grpc-port", self.grpc_port)
            _check_bindable("--web-port", self.web_port)


def _viewer_executable() -> str | None:
    import shutil
    import sys

    here = Path(sys.executable).parent / "rerun"
    return str(here) if here.exists() else shutil.which("rerun")


def web_viewer_url(viewers: Viewers) -> str:
    """Where ``--serve`` hosts the web viewer, connected to its gRPC server."""
    return (f"http://127.0.0.1:{viewers.web_port}/?url="
            f"rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{viewers.grpc_port}%2Fproxy")
