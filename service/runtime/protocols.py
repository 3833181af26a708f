"""uvicorn's HTTP protocols, as the service serves them.

:class:`HttpToolsProtocol` is uvicorn's httptools protocol with one defect
mended: a request that asks to upgrade to a protocol the server does not
speak (``Upgrade: h2c``, which Java's ``HttpClient`` and Spring's
``RestClient`` send on a first request by default, and ``curl --http2``) lost
its body. llhttp stops at the end of such a request's head and hands back the
rest as the upgraded protocol's bytes; uvicorn declines the upgrade but
never parses the rest, so the app saw an empty body (uvicorn issue #2722,
open). RFC 9110 §7.8 lets a server ignore an Upgrade and answer as HTTP/1.1,
as the h11 protocol does: here, after the declined upgrade, the head is
replayed to a fresh parser without the Upgrade header (its callbacks for the
head are skipped: the request and its cycle already exist), followed by the
rest, so the body reaches the app and later requests on the connection are
parsed as usual. (llhttp also ends an upgrade request at its head, as if it
had no body; that end is ignored, the replayed request's own end counts.)
"""

from __future__ import annotations

import contextlib

import httptools
from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol as UvicornHttpTools


class HttpToolsProtocol(UvicornHttpTools):
    """uvicorn's httptools protocol that answers a declined Upgrade as HTTP/1.1."""

    _replaying_head = False

    def data_received(self, data: bytes) -> None:
        # uvicorn's own, but for what follows a declined upgrade.
        self._unset_keepalive_if_required()
        try:
            self.parser.feed_data(data)
        except httptools.HttpParserError:
            self._invalid()
        except httptools.HttpParserUpgrade as upgrade:
            if self._should_upgrade():
                self.handle_websocket_upgrade()
            else:
                self._continue_as_http11(data[_offset_of(upgrade) :])

    def _invalid(self) -> None:
        message = "Invalid HTTP request received."
        self.logger.warning(message)
        self.send_400_response(message)

    def _continue_as_http11(self, rest: bytes) -> None:
        self.parser = httptools.HttpRequestParser(self)
        with contextlib.suppress(AttributeError):  # httptools < 0.6.3 has no leniencies
            self.parser.set_dangerous_leniencies(lenient_data_after_close=True)
        self._replaying_head = True
        try:
            self.parser.feed_data(self._head_without_upgrade() + rest)
        except httptools.HttpParserError:
            self._invalid()

    def _head_without_upgrade(self) -> bytes:
        lines = [self.scope["method"].encode(), b" ", self.url or b"/", b" HTTP/1.1\r\n"]
        for name, value in self.headers:
            if name == b"upgrade":
                continue
            if name == b"connection":
                tokens = [t.strip() for t in value.split(b",") if t.strip().lower() != b"upgrade"]
                if not tokens:
                    continue
                value = b", ".join(tokens)
            lines += [name, b": ", value, b"\r\n"]
        lines.append(b"\r\n")
        return b"".join(lines)

    # While the head is replayed, the request it belongs to is already under way.
    def on_message_begin(self) -> None:
        if not self._replaying_head:
            super().on_message_begin()

    def on_url(self, url: bytes) -> None:
        if not self._replaying_head:
            super().on_url(url)

    def on_header(self, name: bytes, value: bytes) -> None:
        if not self._replaying_head:
            super().on_header(name, value)

    def on_headers_complete(self) -> None:
        if self._replaying_head:
            self._replaying_head = False
            return
        super().on_headers_complete()

    def on_message_complete(self) -> None:
        # llhttp ends an upgrade request at its head, before any body: for a declined
        # upgrade the body is still to come, through the replaying parser.
        if self.parser.should_upgrade() and not self._should_upgrade():
            return
        super().on_message_complete()


def _offset_of(upgrade: Exception) -> int:
    """Where the request's head ended in the data parsed (httptools says so)."""
    return int(upgrade.args[0]) if upgrade.args else 0
