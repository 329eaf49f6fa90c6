"""The server's door: the Host names it answers to, the origins that may change anything, and the
headers every answer carries.

* **DNS rebinding.** A web page on ``evil.example`` can have that name resolve to ``127.0.0.1``
  and then talk to a server on loopback as if it were its own; the browser still sends
  ``Host: evil.example``. So only loopback names are answered (``localhost``, ``*.localhost``,
  ``127.x.y.z``, ``[::1]``), the address the server listens on, and the names in ``hosts``
  (what ``--host`` names). A server that listens on every address (``0.0.0.0``, ``::``) also
  answers to bare IP addresses, which no rebinding can forge. Any other Host is answered 400.
* **Cross-origin requests.** Any page the user visits may post a form or a ``fetch`` to
  loopback (a multipart upload needs no permission). A request that could change something
  (any method but GET, HEAD and OPTIONS) is answered 403 when the browser says it comes from
  another origin: an ``Origin`` that is not this server's, or ``null``, or without ``Origin``
  a ``Sec-Fetch-Site`` of ``cross-site`` or ``same-site``. Clients that are not browsers send
  neither header and are let through.
* **Headers.** Every answer says ``X-Content-Type-Options: nosniff``, may not be framed
  (``X-Frame-Options: DENY`` and the CSP's ``frame-ancestors 'none'``), loads scripts, styles
  and data from this server only, and sends no referrer.
"""

from __future__ import annotations

import ipaddress
import json
from collections.abc import Awaitable, Callable, Iterable, MutableMapping
from typing import Any
from urllib.parse import urlsplit

from csgpt.errors import abridged

__all__ = ["CONTENT_SECURITY_POLICY", "SECURITY_HEADERS", "Door", "host_allowed", "split_host"]

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
App = Callable[[Scope, Receive, Send], Awaitable[None]]

CONTENT_SECURITY_POLICY = (
    "default-src 'self'; script-src 'self'; connect-src 'self'; img-src 'self' data: blob:; "
    "style-src 'self' 'unsafe-inline'; object-src 'none'; base-uri 'none'; form-action 'none'; "
    "frame-ancestors 'none'"
)
"""The page's policy: its own files only (the page sets styles from its scripts), never in a frame."""

SECURITY_HEADERS: tuple[tuple[bytes, bytes], ...] = (
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"DENY"),
    (b"content-security-policy", CONTENT_SECURITY_POLICY.encode()),
    (b"referrer-policy", b"no-referrer"),
    (b"cross-origin-opener-policy", b"same-origin"),
    (b"cross-origin-resource-policy", b"same-origin"),
)
"""Sent with every answer."""

SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
WILDCARDS = frozenset({"0.0.0.0", "::"})
SHOWN = 60
"""The most characters of a refused Host or Origin an error message repeats."""

ONLY_THE_PAGE = "only the page this server serves may open parts or start completions"


def _shown(value: str) -> str:
    return abridged(repr(value), SHOWN)


def split_host(host: str) -> tuple[str, int | None] | None:
    """A Host header's name (lower case, IPv6 without brackets) and port, or ``None`` when malformed."""
    host = host.strip().lower()
    if host.startswith("["):
        name, sep, rest = host[1:].partition("]")
        if not sep or (rest and not rest.startswith(":")):
            return None
        port_text = rest[1:] if rest else ""
    else:
        name, _, port_text = host.partition(":")
        if ":" in port_text:
            return None
    if not name or (port_text and not port_text.isdigit()):
        return None
    return name, int(port_text) if port_text else None


def _ip(name: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    try:
        return ipaddress.ip_address(name)
    except ValueError:
        return None


def host_allowed(name: str, listening: str | None, hosts: Iterable[str] = ()) -> bool:
    """Whether the server answers to Host ``name`` (from :func:`split_host`).

    Args:
        name: the host name of the request, lower case.
        listening: the address the server listens on, if known.
        hosts: further names to answer to.
    """
    ip = _ip(name)
    if name == "localhost" or name.endswith(".localhost") or (ip is not None and ip.is_loopback):
        return True
    if name in {h.strip().strip("[]").lower() for h in hosts}:
        return True
    if listening is not None:
        listening = listening.strip("[]").lower()
        if name == listening or (listening in WILDCARDS and ip is not None):
            return True
    return False


def _same_origin(origin: str, host: str, scheme: str) -> bool:
    """Whether an ``Origin`` header names this server: the request's scheme, Host name and port."""
    parts = urlsplit(origin)
    if parts.scheme != scheme or scheme not in ("http", "https") or not parts.netloc:
        return False
    default = 80 if scheme == "http" else 443
    ours, theirs = split_host(host), split_host(parts.netloc)
    if ours is None or theirs is None:
        return False
    return ours[0] == theirs[0] and (ours[1] or default) == (theirs[1] or default)


class Door:
    """Wraps an ASGI app: refuses foreign Host names and cross-origin changes, adds the security headers.

    Args:
        app: the app.
        hosts: Host names to answer to besides loopback and the address the server listens on.
    """

    def __init__(self, app: App, hosts: Iterable[str] = ()) -> None:
        self.app, self.hosts = app, tuple(hosts)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def guarded_send(message: Message) -> None:
            if message["type"] == "http.response.start":
                message["headers"] = [*message.get("headers", []), *SECURITY_HEADERS]
            await send(message)

        refusal = self.refusal(scope)
        if refusal is not None:
            status, text = refusal
            body = json.dumps({"error": text}).encode()
            headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
            await guarded_send({"type": "http.response.start", "status": status, "headers": headers})
            await guarded_send({"type": "http.response.body", "body": body})
            return
        await self.app(scope, receive, guarded_send)

    def refusal(self, scope: Scope) -> tuple[int, str] | None:
        """Why the request is refused (its status and message), or ``None`` when it may pass."""
        headers: dict[bytes, bytes] = {}
        for key, value in scope.get("headers") or []:
            headers.setdefault(key.lower(), value)
        host = headers.get(b"host", b"").decode("latin-1")
        server = scope.get("server")
        listening = str(server[0]) if server else None
        split = split_host(host)
        if split is None or not host_allowed(split[0], listening, self.hosts):
            return 400, (
                f"this server answers only to localhost and the address it listens on, not to Host {_shown(host)}: "
                "open it as http://localhost:<port>/"
            )
        if scope.get("method", "GET") in SAFE_METHODS:
            return None
        origin = headers.get(b"origin")
        if origin is not None:
            text = origin.decode("latin-1")
            if not _same_origin(text, host, str(scope.get("scheme", "http"))):
                return 403, f"refused a cross-origin request from {_shown(text)}: {ONLY_THE_PAGE}"
            return None
        site = headers.get(b"sec-fetch-site", b"").decode("latin-1").lower()
        if site in ("cross-site", "same-site"):
            return 403, f"refused a {site} request: {ONLY_THE_PAGE}"
        return None
