"""``python -m service``: see :mod:`service.runtime.serve`."""

from .runtime.serve import main

main()
