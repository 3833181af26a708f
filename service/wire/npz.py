"""Several ``.npy`` arrays in one body: an uncompressed ``.npz`` archive (NumPy's ``savez``).

An ``.npz`` is a zip archive of ``.npy`` files. Only what ``numpy.savez`` writes is
read: at most :data:`MAX_MEMBERS` members, each stored (not compressed: a
compressed member could inflate far beyond the body limit), each named
``<name>.npy``, and an end-of-central-directory record in the last 22 bytes (no
archive comment), whose entry count is checked before the archive is opened,
so that a body of a million tiny members costs nothing to refuse. Each member
is then read as a ``.npy`` file (:mod:`.npy`: never unpickled).

Errors: :class:`~.npy.MalformedNpyError` (400) for anything else.
"""

from __future__ import annotations

import io
import struct
import zipfile

from .npy import MalformedNpyError

#: A zip archive starts with a local file header.
ZIP_MAGIC = b"PK\x03\x04"
_END_OF_DIRECTORY = b"PK\x05\x06"
_END_BYTES = 22
#: More members than any request has array fields.
MAX_MEMBERS = 8


def is_npz(body: bytes | bytearray) -> bool:
    """Whether ``body`` is a zip archive (by its first bytes), to be read as an .npz."""
    return bytes(body[: len(ZIP_MAGIC)]) == ZIP_MAGIC


def members(body: bytes | bytearray) -> dict[str, bytes]:
    """The ``.npy`` bytes of each member of the .npz ``body``, by name (without ``.npy``)."""
    end = bytes(body[-_END_BYTES:])
    if len(body) < _END_BYTES or end[:4] != _END_OF_DIRECTORY:
        raise MalformedNpyError(
            "the .npz body has no end-of-directory record in its last 22 bytes (as "
            "numpy.savez writes it, without an archive comment)"
        )
    count = int.from_bytes(end[10:12], "little")
    if count > MAX_MEMBERS:
        raise MalformedNpyError(f"the .npz body has {count} members, more than {MAX_MEMBERS}")
    found: dict[str, bytes] = {}
    try:
        with zipfile.ZipFile(io.BytesIO(body)) as archive:
            for info in archive.infolist():
                if info.compress_type != zipfile.ZIP_STORED:
                    raise MalformedNpyError(
                        f"the .npz member {info.filename!r} is compressed: send numpy.savez's "
                        "archive, not savez_compressed's"
                    )
                name = info.filename.removesuffix(".npy")
                if name == info.filename or name in found:
                    raise MalformedNpyError(
                        f"the .npz member {info.filename!r}: each member is one <name>.npy, once"
                    )
                found[name] = archive.read(info)
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, struct.error, ValueError) as error:
        reason = str(error).splitlines()[0][:200] if str(error) else type(error).__name__
        raise MalformedNpyError(f"the .npz body is not a readable zip archive: {reason}") from None
    except NotImplementedError as error:  # an encryption or a compression zipfile lacks
        raise MalformedNpyError(
            f"the .npz body uses a zip feature not read here: {error}"
        ) from None
    return found
