"""numba's ``njit`` when numba is installed, else the plain function (same results, slower)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["HAVE_NUMBA", "jit"]

try:
    import numba

    HAVE_NUMBA = True

    def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        """Compile ``fn`` in nopython mode, cached on disk; ``.py_func`` is the plain function."""
        return numba.njit(cache=True, nogil=True)(fn)

except ImportError:  # pragma: no cover - numba is a dependency; this keeps a broken install usable
    HAVE_NUMBA = False

    def jit(fn: Callable[..., Any]) -> Callable[..., Any]:
        """Return ``fn`` itself (with ``.py_func`` pointing at it, as numba does)."""
        fn.py_func = fn  # type: ignore[attr-defined]
        return fn
