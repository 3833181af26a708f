"""One BLAS thread per server process, unless the environment says otherwise.

Imported by :mod:`service.app` before anything imports numpy (OpenBLAS reads
``OPENBLAS_NUM_THREADS`` once, when numpy loads it). The service's matrix
products are N×3 by 3×3: nothing to split across threads, while requests
already run concurrently (the threadpool, and ROTATION_WORKERS processes). On
a busy 2-core machine OpenBLAS's own threads, spinning for work, made one
1e6-vector product take 360 ms instead of 9 ms; with one thread the results
are the same bits.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
