"""Rerun viewers fed live: ``--spawn`` starts one (as :func:`rerun.spawn`
does) and ``--connect URL`` reaches one already running; a run is streamed
to them as it is computed, beside its ``.rrd`` file or instead of it.

One :class:`rerun.RecordingStream` feeds every sink (``set_sinks``: a
``FileSink`` for the file, a ``GrpcSink`` per viewer), so a viewer receives
exactly what the file holds, the blueprint included.

A viewer is addressed as the SDK does it, ``rerun+http://HOST:PORT/proxy``
(also ``rerun+https://`` and ``rerun://``, which is https; the SDK's
default is :data:`DEFAULT_URL`).
"""

import contextlib
import os
import socket
import sys
import tempfile
from urllib.parse import urlsplit

from mrdamper.constants.errors import ViewerError

#: The application id of every recording: a viewer groups the runs of
#: ``mrdamper`` under it, and a blueprint sent for it applies to them.
APPLICATION_ID = "mrdamper"

#: The port a Rerun viewer listens on unless told otherwise (``rerun``,
#: :func:`rerun.spawn`).
DEFAULT_PORT = 9876

#: The SDK's default viewer address (:func:`rerun.connect_grpc`).
DEFAULT_URL = f"rerun+http://127.0.0.1:{DEFAULT_PORT}/proxy"

#: URL scheme -> the port where the URL names none, as the SDK reads it.
SCHEMES = {"rerun+http": DEFAULT_PORT, "rerun+https": 443, "rerun": 443}

#: Seconds to wait for a viewer to accept a connection.
CONNECT_TIMEOUT_S = 3.0

#: ``RUST_LOG`` while viewers are fed: the SDK's own lines about its
#: connections off, since the command reports a lost viewer in one line;
#: the rest at the SDK's usual level.
SDK_LOG = "warn,re_grpc_client=off,re_sdk::recording_stream=off"


def quiet_connection_log():
    """:data:`SDK_LOG`, unless ``RUST_LOG`` is set. The SDK reads it when
    ``rerun`` is first imported: call this before."""
    os.environ.setdefault("RUST_LOG", SDK_LOG)


def check_url(text):
    """``text`` if it is a viewer address the SDK accepts
    (``rerun+http://HOST[:PORT]/proxy``, ``rerun+https://``, ``rerun://``),
    else :class:`ValueError` saying what is expected. Only the form is
    checked; :func:`reachable` tries the address."""
    expected = (f"expected a viewer's URL such as {DEFAULT_URL} (scheme "
                f"rerun+http://, rerun+https:// or rerun://, path /proxy)")
    try:
        parts = urlsplit(text)
        port = parts.port
    except ValueError as err:
        raise ValueError(f"{text!r}: {err}; {expected}") from None
    scheme, sep, _ = text.partition("://")
    if scheme not in SCHEMES or not sep:
        raise ValueError(f"{text!r}: unknown scheme; {expected}")
    if not parts.hostname:
        raise ValueError(f"{text!r}: no host; {expected}")
    if port == 0:
        # the SDK takes it, but nothing can be reached there
        raise ValueError(f"{text!r}: port 0; {expected}")
    if parts.path not in ("/proxy", "/proxy/"):
        raise ValueError(f"{text!r}: the path must be /proxy; {expected}")
    return text


def address(url):
    """(host, port) of a viewer's URL."""
    parts = urlsplit(url)
    return parts.hostname, parts.port or SCHEMES[parts.scheme]


def port_url(port):
    """The URL of the viewer on this machine at ``port``."""
    return f"rerun+http://127.0.0.1:{port}/proxy"


def reachable(url, timeout=CONNECT_TIMEOUT_S):
    """None if something accepts connections at ``url``'s host and port,
    else why not (the connection refused, an unknown host, no answer)."""
    host, port = address(url)
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except socket.gaierror as err:
        return f"unknown host {host} ({err.strerror or err})"
    except TimeoutError:
        return f"no answer from {host}:{port} within {timeout:g} s"
    except ConnectionRefusedError:
        return f"nothing listens at {host}:{port}"
    except OSError as err:
        return f"cannot reach {host}:{port} ({err.strerror or err})"
    return None


@contextlib.contextmanager
def _output_to(path):
    """Standard output and error (the file descriptors, which a child
    process inherits) go to ``path`` inside the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    log = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    try:
        os.dup2(log, 1)
        os.dup2(log, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved + [log]:
            os.close(fd)


def _last_words(path):
    """The last line the viewer wrote in the log ``path`` (not the SDK's
    own warnings), without its colours and timestamp."""
    import re
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            text = handle.read()
    except OSError:
        return ""
    plain = re.sub(r"\x1b\[[0-9;]*m", "", text)
    found = [re.sub(r"^\d{4}-\d\d-\d\dT\S+\s+", "", line.strip())
             for line in plain.splitlines()
             if line.strip() and "re_sdk::" not in line]
    return found[-1] if found else ""


def spawn(port=DEFAULT_PORT):
    """Start a Rerun viewer listening on ``port`` with :func:`rerun.spawn`
    (the ``rerun`` executable found on ``PATH``; a viewer already listening
    there is used instead) and return its URL; the data is sent by
    :func:`recording`.

    The viewer outlives the command. Its own output goes to a log file, not
    to the command's standard output and error: a detached process holding
    them would keep a pipe reading them open after the command ends.

    Raises
    ------
    ViewerError
        If no viewer executable is found or the viewer does not start
        (then with the last line it printed).
    """
    url = port_url(port)
    if reachable(url, timeout=1.0) is None:
        return url
    import rerun as rr
    # rerun.spawn does nothing for a recording that is not enabled, and a
    # fresh process has none: a stream of its own, never logged to.
    stream = rr.RecordingStream(APPLICATION_ID, send_properties=False)
    fd, log = tempfile.mkstemp(prefix="mrdamper-rerun-viewer-",
                               suffix=".log")
    os.close(fd)
    try:
        with _output_to(log):
            try:
                rr.spawn(port=port, connect=False, recording=stream)
            except RuntimeError as err:
                # e.g. "Failed to find Rerun Viewer executable in PATH."
                reason = str(err).strip().splitlines()[0]
                raise ViewerError(f"cannot start the Rerun viewer: "
                                  f"{reason}") from None
        problem = reachable(url, timeout=1.0)
        if problem is not None:
            said = _last_words(log)
            raise ViewerError(
                f"the Rerun viewer did not start listening on port {port}"
                + (f"; it said: {said}" if said else f" ({problem})"))
    finally:
        # the viewer may hold the log open: it goes when the viewer exits
        with contextlib.suppress(OSError):
            os.unlink(log)
    return url


def recording(path=None, urls=(), default_blueprint=None):
    """A :class:`rerun.RecordingStream` of ``mrdamper`` that writes the
    ``.rrd`` file ``path`` (if given) and streams to the viewers at
    ``urls``, each sent ``default_blueprint``."""
    import rerun as rr
    if path is None and not urls:
        raise ValueError("a recording needs a file or a viewer")
    rec = rr.RecordingStream(APPLICATION_ID)
    if not urls:
        rec.save(path, default_blueprint=default_blueprint)
        return rec
    sinks = [rr.FileSink(path)] if path is not None else []
    sinks += [rr.GrpcSink(url) for url in dict.fromkeys(urls)]
    rec.set_sinks(*sinks, default_blueprint=default_blueprint)
    return rec


def finish(rec, urls=()):
    """Flush ``rec`` to its sinks; None, or where there were viewers and
    the flush failed, why (a viewer that went away). The file sink is
    closed by ``rec.disconnect()`` either way."""
    try:
        rec.flush()
    except RuntimeError as err:
        if not urls:
            raise
        return str(err).strip().splitlines()[0]
    return None


def lost_viewer(urls, problem):
    """The error of viewers that did not receive the whole recording."""
    where = ", ".join(dict.fromkeys(urls))
    return ViewerError(f"the Rerun viewer at {where} did not receive the "
                       f"whole run: {problem}")
