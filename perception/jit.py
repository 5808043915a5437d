"""numba's ``njit`` with a writable on-disk cache.

Compiled kernels are cached next to their module (``cache=True``); where the
package directory is read-only (an installed wheel, a shared checkout) the
cache goes to the temporary directory instead, so importing never fails and a
second process does not recompile.

Kernels with ``parallel=True`` run on numba's OpenMP threading layer (Debian's
``libgomp1``, which the setup installs).  It is thread-safe, and the Streamlit
app calls the kernels from several threads, which numba's fallback
``workqueue`` layer does not allow; numba's ``threadsafe`` choice would try
TBB first and warn about the older TBB on the path.  ``NUMBA_THREADING_LAYER``
overrides the choice.  OpenMP's threads sleep as soon as a kernel ends
(``OMP_WAIT_POLICY=PASSIVE`` unless set): with GNU OpenMP's default spinning,
two processes that run kernels at once on a 2-core machine were six times
slower than each run serially (teaching a whole model at voxel 0.025: 770 ms
against 130 ms); passive waiting costs a single process little.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # read when numba loads libgomp
if "NUMBA_CACHE_DIR" not in os.environ and not os.access(Path(__file__).parent, os.W_OK):
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(tempfile.gettempdir(), "seewhy-numba")

import numba  # noqa: E402
from numba import njit  # noqa: E402

if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "omp"

__all__ = ["njit"]
