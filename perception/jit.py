"""numba's ``njit`` with a writable on-disk cache.

Compiled kernels are cached next to their module (``cache=True``); where the
package directory is read-only (an installed wheel, a shared checkout) the
cache goes to the temporary directory instead, so importing never fails and a
second process does not recompile.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

if "NUMBA_CACHE_DIR" not in os.environ and not os.access(Path(__file__).parent, os.W_OK):
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(tempfile.gettempdir(), "seewhy-numba")

from numba import njit  # noqa: E402

__all__ = ["njit"]
