"""The API keys file: its format, the keys' digests, and reading it again when it changes.

The file (``ROTATION_API_KEYS_FILE``) holds one key a line, as ``name:digest``::

    # Comments start with '#', on a line of their own or after an entry.
    ci-pipeline:5d41402abc4b2a76b9719d911017c592ae8f0a6b1b8c7d6e5f4a3b2c1d0e9f8a
    dashboard:0f1e2d3c4b5a69788796a5b4c3d2e1f00f1e2d3c4b5a69788796a5b4c3d2e1f0

``name`` (letters, digits, ``.``, ``_``, ``-``; up to 64) is what the access
log and the metrics show; ``digest`` is the SHA-256 of the key, 64 hex
digits. The key itself is never stored: ``python -m service.keys new NAME``
draws one and prints it once, with its line.

Why SHA-256 and no slow KDF (bcrypt, scrypt, Argon2): those exist because
passwords are guessable, so a stolen digest can be attacked by trying likely
passwords. A key drawn here is 256 random bits; no guess list helps, and
2^256 SHA-256 evaluations is as out of reach as 2^256 of anything. A slow KDF
would only make every request pay milliseconds for nothing.

Read again without a restart (:class:`KeyRing`): at most once a second, on a
request, the file's size, mtime and inode are compared with the last read's;
when they differ it is parsed again and the new set replaces the old in one
assignment. A file that no longer parses (or is gone) keeps the last good set,
and says so in the log once per version of the file. Write the new file
beside the old and rename it over (``mv``), so no reader sees half of it.
"""

from __future__ import annotations

import functools
import hashlib
import hmac
import logging
import re
import secrets
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

logger = logging.getLogger("service.keys")

#: A name as the log and the metrics show it: nothing to escape in either.
NAME = re.compile(r"[A-Za-z0-9._-]{1,64}")
DIGEST = re.compile(r"[0-9a-fA-F]{64}")
#: What a drawn key starts with, so that one found in a log or a repository is recognised.
KEY_PREFIX = "rk_"
#: Longer than any key this service draws (46 characters), short enough that hashing
#: a hostile header costs nothing: a longer value is refused before it is hashed.
MAX_KEY_LENGTH = 256
#: Larger than any honest keys file (some 80 bytes an entry).
MAX_FILE_BYTES = 1024 * 1024
#: How often, at most, the file's metadata is looked at.
RECHECK_SECONDS = 1.0


class KeyFileError(ValueError):
    """The keys file cannot be read or does not parse; the message names the line."""


def digest(key: bytes) -> bytes:
    """The SHA-256 of a key: what the file stores and what a request's key is compared by."""
    return hashlib.sha256(key).digest()


def new_key() -> str:
    """A fresh key: 256 random bits, URL-safe base64, with :data:`KEY_PREFIX`."""
    return KEY_PREFIX + secrets.token_urlsafe(32)


def entry(name: str, key: str) -> str:
    """The keys file's line for ``key`` under ``name``."""
    if not NAME.fullmatch(name):
        raise ValueError(f"key name {name!r} is not 1 to 64 of letters, digits, '.', '_', '-'")
    return f"{name}:{digest(key.encode()).hex()}"


def parse(text: str, source: str = "the keys file") -> Mapping[bytes, str]:
    """Each key's digest and its name, from the file's text; :class:`KeyFileError` if
    any line is wrong (a file half understood would refuse keys its writer meant)."""
    names: dict[str, int] = {}
    by_digest: dict[bytes, str] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        content = line.split("#", 1)[0].strip()
        if not content:
            continue
        name, colon, hex_digest = (part.strip() for part in content.partition(":"))
        where = f"{source}, line {number}"
        if not colon or not NAME.fullmatch(name) or not DIGEST.fullmatch(hex_digest):
            raise KeyFileError(
                f"{where}: expected name:sha256-hex (a name of 1 to 64 letters, digits, "
                "'.', '_', '-', then the key's SHA-256 in 64 hex digits)"
            )
        if name in names:
            raise KeyFileError(f"{where}: the name {name!r} is also on line {names[name]}")
        value = bytes.fromhex(hex_digest)
        if value in by_digest:
            raise KeyFileError(f"{where}: the same key as {by_digest[value]!r}")
        names[name] = number
        by_digest[value] = name
    return MappingProxyType(by_digest)


def read(path: Path) -> Mapping[bytes, str]:
    try:
        with path.open("rb") as file:
            data = file.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise KeyFileError(f"keys file {str(path)!r}: {error.strerror or error}") from error
    if len(data) > MAX_FILE_BYTES:
        raise KeyFileError(f"keys file {str(path)!r} is over {MAX_FILE_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise KeyFileError(f"keys file {str(path)!r} is not UTF-8: {error}") from error
    return parse(text, f"keys file {str(path)!r}")


def _version(path: Path) -> tuple[int, int, int, int] | None:
    try:
        status = path.stat()
    except OSError:
        return None
    return (status.st_mtime_ns, status.st_size, status.st_ino, status.st_dev)


@dataclass(frozen=True)
class KeySet:
    """One reading of the file: the names by digest."""

    by_digest: Mapping[bytes, str]

    def name_of(self, key: bytes) -> str | None:
        """The name of ``key``, or None.

        The lookup is by the key's SHA-256 (one hash-table probe, however many
        keys), so its time tells nothing about the keys: the probe's time
        depends on the digest's hash and bytes, which a client cannot steer
        towards a stored key's without a SHA-256 preimage. The stored digest
        is then compared with :func:`hmac.compare_digest` (against a dummy
        when none was found), once, whatever the outcome.
        """
        wanted = digest(key)
        name = self.by_digest.get(wanted)
        stored = self._stored.get(wanted, _NO_DIGEST)
        return name if hmac.compare_digest(stored, wanted) and name is not None else None

    @functools.cached_property
    def _stored(self) -> Mapping[bytes, bytes]:
        """Each stored digest by itself: the bytes the file gave, for the final comparison."""
        return {stored: stored for stored in self.by_digest}


_NO_DIGEST = b"\x00" * 32


class KeyRing:
    """The keys now in force, read again when the file changes (see the module docstring).

    Made at startup, where a file that does not parse is an error
    (:class:`KeyFileError`): a service must not start open, or closed, by mistake.
    """

    def __init__(self, path: Path, clock: Callable[[], float] = time.monotonic) -> None:
        self.path = path
        self.clock = clock
        self._seen = _version(path)
        self.keys = KeySet(read(path))
        self._next_check = clock() + RECHECK_SECONDS
        if not self.keys.by_digest:
            logger.warning("keys file %r holds no keys: every keyed request is refused", str(path))

    def current(self) -> KeySet:
        """The keys in force, after a look at the file if a second has passed."""
        now = self.clock()
        if now >= self._next_check:
            self._next_check = now + RECHECK_SECONDS
            self._reload_if_changed()
        return self.keys

    def _reload_if_changed(self) -> None:
        version = _version(self.path)
        if version == self._seen:
            return
        self._seen = version  # a broken version is reported once, not every second
        try:
            keys = KeySet(read(self.path))
        except KeyFileError as error:
            logger.error(
                "%s; the %d keys read before stay in force", error, len(self.keys.by_digest)
            )
            return
        self.keys = keys  # one assignment: a request sees the old set or the new one
        logger.info("keys file %r read again: %d keys", str(self.path), len(keys.by_digest))


__all__ = [
    "MAX_KEY_LENGTH",
    "KeyFileError",
    "KeyRing",
    "KeySet",
    "digest",
    "entry",
    "new_key",
    "parse",
    "read",
]
