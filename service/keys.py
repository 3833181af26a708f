"""``python -m service.keys``: make a keys file's entries, and check a file.

    python -m service.keys new NAME    # a fresh key, printed once, and its line
    python -m service.keys check FILE  # parse FILE as the service would; list its names

The key is printed to stdout once and kept nowhere: give it to the client,
add the line to the file (``ROTATION_API_KEYS_FILE``). The file format is
:mod:`service.runtime.api_keys`'s, and docs/deployment.md's "API keys".
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .runtime.api_keys import KeyFileError, entry, new_key, read


def main(arguments: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m service.keys", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    new = commands.add_parser("new", help="draw a key; print it and its line for the file")
    new.add_argument("name", help="the key's name, as logs and metrics show it")
    check = commands.add_parser("check", help="parse a keys file; print its names")
    check.add_argument("file", type=Path)
    options = parser.parse_args(arguments)
    if options.command == "new":
        key = new_key()
        try:
            line = entry(options.name, key)
        except ValueError as error:
            parser.error(str(error))
        print(f"key (shown once; give it to the client, store it nowhere else):\n{key}")
        print(f"line for the keys file:\n{line}")
        return 0
    try:
        names = sorted(read(options.file).values())
    except KeyFileError as error:
        print(error, file=sys.stderr)
        return 1
    print(f"{len(names)} keys: {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
