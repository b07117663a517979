"""Viewer addresses: checked before any work, and probed before a gRPC sink is attached (no rerun import).

A live viewer is probed twice before rerun's gRPC sink is attached: a TCP connect (attaching to a
port where nothing listens stalls for ~5 s twice) and an HTTP/2 handshake (rerun's gRPC flush
waits forever on a listener that is not a gRPC server).
"""

from __future__ import annotations

import socket
from urllib.parse import urlparse

from spinevo.errors import SpinevoError

#: The local viewer's default gRPC address (``rerun --bind 127.0.0.1`` listens on port 9876).
DEFAULT_ADDRESS = "rerun+http://127.0.0.1:9876/proxy"

#: URL schemes a Rerun gRPC sink accepts.
ADDRESS_SCHEMES = ("rerun", "rerun+http", "rerun+https")

# HTTP/2 client connection preface followed by an empty SETTINGS frame (RFC 9113 §3.4): a gRPC
# server (the Rerun viewer is one) answers with its own SETTINGS frame.
_H2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])


def check_address(address: str) -> str:
    """Validate a viewer address before any work; return it in the form a gRPC sink accepts.

    Expected: ``rerun+http://HOST:PORT/proxy`` (schemes ``rerun``, ``rerun+http`` or
    ``rerun+https``; port an integer in 1..65535; the path ``/proxy`` is added when missing).

    Raises
    ------
    SpinevoError
        One line naming the address and what was expected.
    """
    expected = "expected rerun+http://HOST:PORT/proxy (e.g. the default " + DEFAULT_ADDRESS + ")"
    if not isinstance(address, str) or not address.strip():
        raise SpinevoError(f"viewer address {address!r} is invalid: empty; {expected}")
    text = address.strip()
    url = urlparse(text)
    if url.scheme not in ADDRESS_SCHEMES:
        got = f"scheme {url.scheme!r}" if url.scheme else "no scheme"
        raise SpinevoError(f"viewer address {address!r} is invalid: {got}, "
                           f"expected one of {', '.join(ADDRESS_SCHEMES)}; {expected}")
    if not url.hostname:
        raise SpinevoError(f"viewer address {address!r} is invalid: no host; {expected}")
    try:
        port = url.port
    except ValueError:
        port_text = url.netloc.rpartition(":")[2]
        raise SpinevoError(f"viewer address {address!r} is invalid: port {port_text!r} is not an "
                           f"integer in 1..65535; {expected}") from None
    if port is None or not 1 <= port <= 65535:
        raise SpinevoError(f"viewer address {address!r} is invalid: "
                           + ("no port" if port is None else f"port {port} is outside 1..65535")
                           + f"; {expected}")
    if url.path not in ("", "/", "/proxy") or url.query or url.fragment:
        raise SpinevoError(f"viewer address {address!r} is invalid: path {url.path!r}, "
                           f"expected /proxy; {expected}")
    host = f"[{url.hostname}]" if ":" in url.hostname else url.hostname
    return f"{url.scheme}://{host}:{port}/proxy"


def _host_port(address: str) -> tuple[str, int]:
    url = urlparse(address.replace("rerun+http", "http", 1))
    return url.hostname or "127.0.0.1", url.port or 9876


def viewer_listening(address: str = DEFAULT_ADDRESS, timeout: float = 0.2) -> bool:
    """True if something accepts TCP connections at the host/port of a Rerun gRPC ``address``."""
    try:
        with socket.create_connection(_host_port(address), timeout=timeout):
            return True
    except OSError:
        return False


def speaks_grpc(address: str, timeout: float = 1.0) -> bool:
    """True if the listener at ``address`` answers an HTTP/2 handshake (as a Rerun viewer does).

    Sends the client preface and an empty SETTINGS frame and waits at most ``timeout`` s for the
    server's first frame, which must be a SETTINGS frame (type 4). A TCP listener that is not a
    gRPC server (silent, or speaking another protocol) fails this check; attaching rerun's gRPC
    sink to it would make the final flush wait forever.
    """
    try:
        with socket.create_connection(_host_port(address), timeout=timeout) as sock:
            sock.settimeout(timeout)
            sock.sendall(_H2_PREFACE)
            head = b""
            while len(head) < 9:
                part = sock.recv(9 - len(head))
                if not part:
                    return False
                head += part
    except OSError:
        return False
    return head[3] == 4 and head[4] & 1 == 0  # a SETTINGS frame, not an ACK


__all__ = ["DEFAULT_ADDRESS", "ADDRESS_SCHEMES", "check_address", "viewer_listening", "speaks_grpc"]
