"""Whether this process may fork the sweep's workers.

A forked child starts from a copy of the parent, the loaded kernels included, at once; it also
inherits every lock as it was.  A process with other threads (a notebook kernel, a Dask client)
may fork while one of them holds a lock the child needs (h5py's, logging's), so it does not.
"""
from __future__ import annotations

import multiprocessing
import sys
import threading


def fork_available() -> bool:
    """Whether forked processes can be used: Linux (prctl, and fork is its usual start method)."""
    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def fork_is_safe() -> bool:
    """``fork_available`` and no other thread in this process that could hold a lock."""
    return fork_available() and threading.active_count() == 1
