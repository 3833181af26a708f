"""Several ``.npy`` arrays in one body: an uncompressed ``.npz`` archive (NumPy's ``savez``).

An ``.npz`` is a zip archive of ``.npy`` files. Only what ``numpy.savez`` writes is
read, and its layout is checked before any member's data is touched, so that a
hostile archive costs no more than its own bytes:

- the end-of-central-directory record is the last 22 bytes (no archive comment),
  and both its entry counts are at most :data:`MAX_MEMBERS`;
- the central directory is at most :data:`MAX_DIRECTORY_BYTES` and ends where that
  record starts (nothing hidden between, no Zip64 records);
- every member is stored (a compressed member could inflate far beyond the body
  limit), named ``<name>.npy``, once, and ``name`` is one the caller accepts;
- members do not overlap: each one's local header and data end before the next
  one starts, and before the directory.

Each member's data is then a view of the body (no copy; its CRC is not checked,
as a ``.npy`` body's bytes are not), read as a ``.npy`` file by :mod:`.npy`
(never unpickled).

Errors: :class:`~.npy.MalformedNpyError` (400) for a body that breaks any of this;
:class:`UnknownMemberError` for a member the caller does not accept.
"""

from __future__ import annotations

import io
import struct
import zipfile
from collections.abc import Collection

from .npy import MalformedNpyError

#: A zip archive starts with a local file header.
ZIP_MAGIC = b"PK\x03\x04"
_END_OF_DIRECTORY = b"PK\x05\x06"
_END_BYTES = 22
_LOCAL_HEADER_BYTES = 30
#: More members than any request has array fields.
MAX_MEMBERS = 8
#: Each directory entry is 46 bytes, a name, and numpy's Zip64 extra field.
MAX_DIRECTORY_BYTES = MAX_MEMBERS * 1024


class UnknownMemberError(Exception):
    """A well-formed member whose name the caller does not accept; ``name`` says which."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.name = name


def is_npz(body: bytes | bytearray) -> bool:
    """Whether ``body`` is a zip archive (by its first bytes), to be read as an .npz."""
    return bytes(body[: len(ZIP_MAGIC)]) == ZIP_MAGIC


def _malformed(reason: str) -> MalformedNpyError:
    return MalformedNpyError(f"the .npz body {reason}")


def _directory(body: bytes | bytearray) -> list[zipfile.ZipInfo]:
    """The members listed by the archive's central directory, after checking its bounds."""
    if len(body) < _END_BYTES or bytes(body[-_END_BYTES:-18]) != _END_OF_DIRECTORY:
        raise _malformed(
            "has no end-of-directory record in its last 22 bytes (numpy.savez writes one, "
            "without an archive comment)"
        )
    _, _, here, total, size, offset, _ = struct.unpack("<4HIIH", bytes(body[-18:]))
    if max(here, total) > MAX_MEMBERS:
        raise _malformed(f"has {max(here, total)} members, more than {MAX_MEMBERS}")
    if size > MAX_DIRECTORY_BYTES or offset + size != len(body) - _END_BYTES:
        raise _malformed("has a central directory other than numpy.savez writes")
    try:
        with zipfile.ZipFile(io.BytesIO(body)) as archive:
            members = archive.infolist()
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, struct.error, ValueError) as error:
        reason = str(error).splitlines()[0][:200] if str(error) else type(error).__name__
        raise _malformed(f"is not a readable zip archive: {reason}") from None
    if len(members) > MAX_MEMBERS:
        raise _malformed(f"has {len(members)} members, more than {MAX_MEMBERS}")
    return members


def members(body: bytes | bytearray, accepted: Collection[str]) -> dict[str, memoryview]:
    """The ``.npy`` bytes (views of ``body``) of each member, by name without ``.npy``."""
    listed = _directory(body)
    directory_start = struct.unpack("<I", bytes(body[-6:-2]))[0]
    names: dict[str, zipfile.ZipInfo] = {}
    for info in listed:
        name = info.filename.removesuffix(".npy")
        if name == info.filename or name in names:
            raise _malformed(f"member {info.filename!r}: each member is one <name>.npy, once")
        if info.compress_type != zipfile.ZIP_STORED or info.compress_size != info.file_size:
            raise _malformed(
                f"member {info.filename!r} is compressed: send numpy.savez's archive, not "
                "savez_compressed's"
            )
        if name not in accepted:
            raise UnknownMemberError(name)
        names[name] = info
    view = memoryview(body)
    found: dict[str, memoryview] = {}
    end_of_previous = 0
    for name, info in sorted(names.items(), key=lambda item: item[1].header_offset):
        start = info.header_offset
        head = bytes(body[start : start + _LOCAL_HEADER_BYTES])
        if start < end_of_previous or len(head) < _LOCAL_HEADER_BYTES or head[:4] != ZIP_MAGIC:
            raise _malformed(f"member {info.filename!r} overlaps another, or has no header")
        name_bytes, extra_bytes = struct.unpack("<HH", head[26:30])
        data = start + _LOCAL_HEADER_BYTES + name_bytes + extra_bytes
        end_of_previous = data + info.compress_size
        if end_of_previous > directory_start:
            raise _malformed(f"member {info.filename!r} runs into the central directory")
        found[name] = view[data:end_of_previous]
    return found
