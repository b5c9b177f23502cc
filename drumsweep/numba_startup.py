"""What numba does once per process before its first kernel, made cheaper.

The first kernel a process compiles or loads from the cache makes numba load its registries,
and with them ``numba.np.arraymath``, which checks that BLAS is there by ``import
scipy.linalg.cython_blas``.  That import runs ``scipy/linalg/__init__.py`` first, and with it
scipy's array-API layer and ``numpy.f2py``: about half a second on a 2-core machine, in every
``drumsweep run`` (``python scripts/cold_start.py --breakdown`` measures it), for a module whose
functions no kernel here calls.  Loading the ``cython_blas`` extension by itself under its full
name, before numba asks for it, answers numba's check without that package import; ``import
scipy.linalg`` later still runs it, in a process that needs it.
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import sys
from pathlib import Path

CYTHON_BLAS = "scipy.linalg.cython_blas"


def load_cython_blas_alone() -> bool:
    """Put ``scipy.linalg.cython_blas`` in ``sys.modules`` without importing ``scipy.linalg``;
    True if it is there afterwards.  Does nothing if it already is, or if ``scipy.linalg``
    already ran; if the extension is not where it should be, numba imports it as usual."""
    if CYTHON_BLAS in sys.modules or "scipy.linalg" in sys.modules:
        return CYTHON_BLAS in sys.modules
    spec = importlib.util.find_spec("scipy")
    if spec is None or spec.origin is None:
        return False
    folder = Path(spec.origin).parent / "linalg"
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = folder / f"cython_blas{suffix}"
        if path.is_file():
            module_spec = importlib.util.spec_from_file_location(CYTHON_BLAS, path)
            module = importlib.util.module_from_spec(module_spec)
            try:
                module_spec.loader.exec_module(module)
            except ImportError:
                return False
            sys.modules[CYTHON_BLAS] = module
            return True
    return False
