"""Fan-out of runs: in the parent (-j 1), on local cores (joblib loky) or on a Dask cluster.

Contract.  A *task* is a list of resolved scenes; :func:`run_task` runs them one after another
in a worker and returns their :class:`~drumsweep.result.RunResult` objects, each carrying
its stored form already encoded in memory and no arrays: the run file by ``store.encode_run``
(trajectory decimated to the stored stride), or, when no trajectory is stored
(``trajectory_stride`` None), its line of the sweep's run table by
``store.encode_run_record``.  Workers compute and return; they never touch the output
folder: only the parent writes, through ``store.write_run_bytes`` or
``store.append_run_records``, as soon as a task's results arrive (``drumsweep.sweep``).

Four executors share three methods: ``start(scenes)`` (compile in the parent the kernel paths
of ``scenes``, the first round's, then begin starting workers in the background),
``results(tasks, trajectory_stride)``, a generator of ``list[RunResult]`` in
completion order (not submission order), and ``close()``.  A local worker process that dies
in the middle of a task (killed, out of memory) makes ``results`` raise :class:`WorkerLost`
(Dask reschedules such a task itself).  The executors:

* :class:`InProcessExecutor` (``jobs == 1``): no pool, the parent runs the tasks itself.
* :class:`ForkExecutor` (``jobs >= 2`` on Linux, the default there): a process pool forked
  from the parent after it loaded the kernels, so workers are ready at once; closing early
  terminates the workers, and a worker dies with its parent (``PR_SET_PDEATHSIG``).
* :class:`LokyExecutor` (``jobs >= 2`` elsewhere, or ``--pool loky``):
  ``joblib.Parallel(n_jobs=jobs, backend="loky", return_as="generator_unordered")``.  loky
  keeps its worker processes between calls, so the rounds of an adaptive search reuse them;
  closing the generator early (Ctrl-C, SIGTERM, an error) makes joblib abort and kill the
  workers.  ``start(scenes)`` dispatches one :func:`warm_up_worker` per worker, so the
  processes start and load those kernel paths from numba's cache (the parent compiled them
  just before) while the parent goes on.  A round of a single task runs in the parent (in
  every local executor).
* :class:`DaskExecutor` (``--scheduler tcp://HOST:PORT``, or ``--scheduler-file PATH``: the
  JSON file a scheduler started by an HPC launcher writes, ``dask scheduler --scheduler-file``,
  dask-mpi, dask-jobqueue): ``distributed.Client(address)`` or ``Client(scheduler_file=PATH)``,
  ``client.submit`` per task, consumed with ``distributed.as_completed``; closing early
  cancels what is still queued.  The workers need drumsweep importable.

Tasks are built by :func:`make_tasks`: short runs are batched so that process overhead
stays small (one task ~ up to ``TASK_SECONDS`` of estimated compute), while there are
enough tasks (``TASKS_PER_WORKER`` per worker) to balance the load.  Scenes are dealt to
tasks round-robin, so the expensive and the cheap end of a scan are mixed.
"""
from __future__ import annotations

import collections
import contextlib
import json
import math
import os
import re
import sys
import threading
import traceback
import warnings
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

from . import store
from .compilation import ensure_compiled, representatives
from .config import ConfigError
from .engine import failed_result, run_scene
from .forking import fork_available, fork_is_safe
from .result import RunResult
from .scene import ResolvedScene

#: Estimated kernel throughput [particle-steps/s] used only to size tasks (an upper bound of
#: the cost: early stops make runs shorter).
PARTICLE_STEPS_PER_SECOND = 2.5e7
#: Target estimated compute per task [s].
TASK_SECONDS = 0.1
#: At least this many tasks per worker when there are enough scenes (load balance).
TASKS_PER_WORKER = 8
#: At most this many runs per task (bounds the parent's write burst and a worker's result list).
MAX_RUNS_PER_TASK = 64
#: Key in ``RunResult.extra`` marking a run that raised a Python exception in the worker: it
#: is reported as failed but not stored, so a rerun tries it again.
EXCEPTION_KEY = "exception"
#: Key in ``RunResult.extra`` holding the run's encoded bytes (``store.encode_run``, or
#: ``store.encode_run_record`` without a trajectory).
ENCODED_KEY = "encoded_run_file"


class SchedulerUnavailable(ConfigError):
    """``--scheduler`` names an address no Dask scheduler answers at, or ``--scheduler-file``
    a file that is missing, is not a scheduler file, or names such an address (bad input: exit 2)."""


@dataclass(frozen=True)
class SchedulerFile:
    """Where a Dask scheduler wrote its address (``--scheduler-file``); pass it as
    ``scheduler`` to :func:`open_executor` (or ``sweep.execute``) instead of an address."""

    path: Path


class WorkerLost(RuntimeError):
    """A worker process died in the middle of a task (killed, out of memory, crashed)."""


def _worker_lost(detail: str) -> WorkerLost:
    return WorkerLost(
        f"a worker process died during a task ({detail}; the out-of-memory killer sends SIGKILL). "
        "Finished runs are kept: rerun the same command to resume, with fewer -j jobs if memory "
        "is short"
    )


# --------------------------------------------------------------------------- worker side
def pin_threads(threads: int = 1) -> None:
    """Set numba's threads in this process to ``threads`` (a worker's: one, so that a sweep of one
    run per core never oversubscribes the cores; ``engine.run_threads``)."""
    import numba

    if numba.get_num_threads() != threads:
        numba.set_num_threads(threads)


def run_task(scenes: Sequence[ResolvedScene], trajectory_stride: int | None, threads: int = 1) -> list[RunResult]:
    """Run ``scenes`` in order; each result carries its encoded run file or, for a
    ``trajectory_stride`` of None, its run-table line, instead of arrays.

    ``threads``: numba's threads each run may use (``engine.run_threads``: a big bed's; the same
    outcome with any number).  A worker's task has one (``pin_threads``): a sweep runs one run per
    core.  More is for the one run of a config without a sweep, in the parent (``sweep.execute``).

    The trajectory, every ``trajectory_stride``-th sample, goes into the run file as the run
    goes (``store.RunFileWriter``, compressed in memory); the outcome, once the run has ended.
    A scene whose run raises is returned as a failed result (``failure_reason`` "error: ...",
    ``extra["exception"]`` set) instead of taking the whole task down.
    """
    pin_threads(threads)
    results = []
    for scene in scenes:
        writer = None
        try:
            writer = store.RunFileWriter(scene) if trajectory_stride is not None else None
            result = run_scene(scene, keep_trajectory=False, frames=None if writer is None else writer.add,
                               stride=trajectory_stride or 1, threads=threads)
        except Exception as exc:  # a bug, not physics: report it, do not store it
            if writer is not None:
                writer.abort()
            result = failed_result(scene, f"error: {type(exc).__name__}: {exc}")
            result.extra[EXCEPTION_KEY] = traceback.format_exc(limit=8)
        else:
            # The worker builds the run's bytes (store owns the layout): its H5MD run file, or
            # without a trajectory its line of the sweep's run table; the parent only writes
            # them, so its serial work per run stays small and the arrays never travel.
            result.extra[ENCODED_KEY] = (store.encode_run_record(result) if writer is None
                                         else writer.finish(result))
        results.append(result)
    return results


# --------------------------------------------------------------------------- tasks
def estimated_seconds(scene: ResolvedScene) -> float:
    """Upper-bound compute estimate of one run (no early stop) [s]."""
    return scene.n_steps * max(1, scene.count) / PARTICLE_STEPS_PER_SECOND


def make_tasks(scenes: Sequence[ResolvedScene], workers: int) -> list[list[ResolvedScene]]:
    """Batch ``scenes`` into tasks for ``workers`` parallel workers (one scene per task if 1)."""
    scenes = list(scenes)
    if not scenes:
        return []
    if workers <= 1:
        return [[scene] for scene in scenes]
    total = sum(estimated_seconds(scene) for scene in scenes)
    n_tasks = max(
        TASKS_PER_WORKER * workers,
        math.ceil(total / TASK_SECONDS),
        math.ceil(len(scenes) / MAX_RUNS_PER_TASK),
    )
    n_tasks = min(n_tasks, len(scenes))
    return [scenes[start::n_tasks] for start in range(n_tasks)]


# --------------------------------------------------------------------------- executors
def warm_up_worker(scenes: Sequence[ResolvedScene]) -> float:
    """Load the kernel paths of ``scenes`` from numba's on-disk cache in a worker (the parent
    filled it); returns seconds taken."""
    import time

    began = time.perf_counter()
    pin_threads(1)
    ensure_compiled(scenes)
    return time.perf_counter() - began


class InProcessExecutor:
    """-j 1: the parent runs every task itself, one scene per task."""

    workers = 1

    def start(self, scenes: Sequence[ResolvedScene] = ()) -> None:
        pass  # the parent compiles each kernel path when its first run starts

    def results(self, tasks: Iterable[Sequence[ResolvedScene]], trajectory_stride: int | None
                ) -> Iterator[list[RunResult]]:
        for task in tasks:
            yield run_task(task, trajectory_stride)

    def close(self) -> None:
        pass


def _quiet_aborts() -> None:
    """Keep an aborted pool (Ctrl-C, SIGTERM) from printing loky's and joblib's shutdown noise.

    After an abort, loky's manager thread may look up a work item that was just cancelled
    (KeyError in thread ExecutorManagerThread) and joblib warns that cancelled tasks were
    not used.  The finished runs are on disk and the user has been told; other exceptions
    and warnings still show.
    """
    global _ABORTS_QUIET
    if _ABORTS_QUIET:
        return
    _ABORTS_QUIET = True
    warnings.filterwarnings("ignore", message=r".*tasks which were still being processed by the workers have "
                                              r"been cancelled")
    previous = threading.excepthook

    def hook(args) -> None:
        if args.exc_type is KeyError and args.thread is not None and args.thread.name == "ExecutorManagerThread":
            return
        previous(args)

    threading.excepthook = hook


_ABORTS_QUIET = False


class LokyExecutor:
    """-j N >= 2: joblib's loky process pool, results in completion order."""

    def __init__(self, jobs: int):
        self.workers = jobs
        self._starting = None
        _quiet_aborts()

    def _parallel(self, n_jobs: int):
        from joblib import Parallel

        # Not used as a context manager: then an aborted generator (Ctrl-C) kills the workers
        # instead of restarting them; loky still reuses its workers between normal calls (as
        # long as n_jobs, and so the workers' environment, stays the same).
        return Parallel(n_jobs=n_jobs, backend="loky", return_as="generator_unordered", batch_size=1,
                        pre_dispatch="4*n_jobs")

    def start(self, scenes: Sequence[ResolvedScene] = ()) -> None:
        """Compile the kernel paths of ``scenes`` here, then start the worker processes in the
        background, each loading those paths from numba's cache (none compiles them again).

        Returns once the parent has compiled (joblib dispatches when called); the first
        ``results`` call waits for the workers' start to finish.
        """
        from joblib import delayed

        if self._starting is None:
            scenes = representatives(scenes)
            ensure_compiled(scenes)
            self._starting = self._parallel(self.workers)(delayed(warm_up_worker)(scenes)
                                                          for _ in range(self.workers))

    def _started(self) -> None:
        if self._starting is not None:
            starting, self._starting = self._starting, None
            try:
                for _ in starting:
                    pass
            finally:
                starting.close()

    def results(self, tasks: Iterable[Sequence[ResolvedScene]], trajectory_stride: int | None
                ) -> Iterator[list[RunResult]]:
        from joblib import delayed

        self._started()
        tasks = list(tasks)
        if not tasks:
            return
        parallel = self._parallel(self.workers if len(tasks) > 1 else 1)  # one task: run it here
        outputs = parallel(delayed(run_task)(task, trajectory_stride) for task in tasks)
        try:
            yield from outputs
        except BrokenProcessPool as exc:  # joblib's TerminatedWorkerError
            codes = re.search(r"exit codes of the workers are \{([^}]*)\}", str(exc))
            raise _worker_lost(f"exit codes {codes.group(1)}" if codes else type(exc).__name__) from None
        finally:
            with warnings.catch_warnings():  # joblib warns that cancelled tasks were not used
                warnings.simplefilter("ignore")
                outputs.close()

    def close(self) -> None:
        if self._starting is not None:  # never used: stop the start-up quietly
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self._starting.close()
            self._starting = None


def _forked_worker_init(parent_pid: int) -> None:
    """Start of a forked worker: the parent owns shutdown and the output folder.

    The parent's interrupt handling is undone (the pool stops a worker with SIGTERM; Ctrl-C
    reaches the parent, which stops the pool).  The worker asks Linux to kill it when the
    parent dies, so a SIGKILLed sweep leaves no worker behind that would keep the inherited
    descriptor of the folder's lock open.  It runs on one of numba's threads (``pin_threads``), and
    only the serial kernels: a process forked from one that ran numba's GNU OpenMP threads may not
    start them again (numba ends such a process), and a sweep runs one run per core anyway.
    """
    import ctypes
    import signal

    pin_threads(1)  # one run per core (the parent may have used threads: its kernels compiled them, or a run)
    signal.setitimer(signal.ITIMER_REAL, 0)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGALRM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.unraisablehook = sys.__unraisablehook__
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


#: prctl option: signal sent to this process when its parent dies (linux/prctl.h).
_PR_SET_PDEATHSIG = 1


def _forked_worker_loop(tasks, results, parent_pid: int) -> None:
    """A forked worker: receive ``(scenes, trajectory_stride)``, send back ``run_task``'s list."""
    _forked_worker_init(parent_pid)
    while True:
        try:
            item = tasks.recv()
        except EOFError:
            return
        if item is None:
            return
        results.send(run_task(*item))


class _ForkedWorker:
    """One forked worker process and its two private pipes (no lock shared with others)."""

    def __init__(self, context):
        task_reader, self.tasks = context.Pipe(duplex=False)
        self.results, result_writer = context.Pipe(duplex=False)
        self.process = context.Process(target=_forked_worker_loop, daemon=True,
                                       args=(task_reader, result_writer, os.getpid()))
        self.process.start()
        # The parent keeps only its own ends: when the worker dies, ``results`` reads EOF.
        task_reader.close()
        result_writer.close()


class ForkExecutor:
    """-j N >= 2 on Linux: worker processes forked from the parent.

    The parent has loaded the kernels before the fork, so a worker is ready at once (a loky
    worker starts a fresh interpreter, imports numba and loads the kernels from the cache,
    which dominates a sweep of a few hundred short runs).  Each worker has
    its own task and result pipe and holds one task at a time; the parent waits on the result
    pipes and on the processes, so a worker that dies (killed, out of memory) is noticed at
    once (:class:`WorkerLost`).  The standard library's pools share locks between workers and
    can wait forever when a worker dies holding one (seen in this project's tests).  The
    workers are forked by ``start()``, before the parent starts any thread (a progress bar's),
    and serve every round; results come in completion order.  Closing early terminates them.
    """

    def __init__(self, jobs: int):
        self.workers = jobs
        self._pool: list[_ForkedWorker] = []

    def start(self, scenes: Sequence[ResolvedScene] = ()) -> None:
        """Compile the kernel paths of ``scenes`` here, then fork the workers (they inherit the
        code; the parent has started no threads yet)."""
        if not self._pool:
            ensure_compiled(scenes)
            import multiprocessing

            sys.stdout.flush()  # a forked worker flushes its copy of the buffers when it ends
            sys.stderr.flush()
            context = multiprocessing.get_context("fork")
            self._pool = [_ForkedWorker(context) for _ in range(self.workers)]

    def results(self, tasks: Iterable[Sequence[ResolvedScene]], trajectory_stride: int | None
                ) -> Iterator[list[RunResult]]:
        from multiprocessing.connection import wait

        tasks = list(tasks)
        if len(tasks) <= 1:  # one task: run it here
            yield from InProcessExecutor().results(tasks, trajectory_stride)
            return
        self.start()  # no-op when execute() has started the workers already
        queue = collections.deque(tasks)
        busy: dict = {}  # result pipe -> worker

        def dispatch(worker: _ForkedWorker) -> None:
            if queue:
                try:
                    worker.tasks.send((queue.popleft(), trajectory_stride))
                except OSError:  # its end of the pipe is closed: it died
                    raise _worker_lost_forked([worker]) from None
                busy[worker.results] = worker

        finished = False
        try:
            for worker in self._pool:
                dispatch(worker)
            while busy:
                ready = wait([*busy, *(w.process.sentinel for w in busy.values())])
                for pipe in ready:
                    if pipe not in busy:  # a sentinel: that process has ended
                        raise _worker_lost_forked([w for w in busy.values() if w.process.sentinel == pipe])
                    try:
                        output = pipe.recv()
                    except (EOFError, OSError):  # died while sending
                        raise _worker_lost_forked([busy[pipe]]) from None
                    dispatch(busy.pop(pipe))  # keep it busy while the parent writes this task's files
                    yield output
            finished = True
        finally:
            if not finished:  # Ctrl-C, SIGTERM, a lost worker or an error in the parent
                self.close(kill=True)

    def close(self, kill: bool = False) -> None:
        pool, self._pool = self._pool, []
        for worker in pool:
            if kill:
                worker.process.terminate()
            else:
                with contextlib.suppress(OSError):
                    worker.tasks.send(None)
        for worker in pool:
            worker.process.join(timeout=5.0)
            if worker.process.exitcode is None:  # pragma: no cover - a stuck worker
                worker.process.kill()
                worker.process.join()
            worker.tasks.close()
            worker.results.close()


def _worker_lost_forked(workers: list[_ForkedWorker]) -> WorkerLost:
    import signal

    def how(code: int | None) -> str:
        if code is None:
            return "exit code unknown"
        if code < 0:
            with contextlib.suppress(ValueError):
                return f"killed by {signal.Signals(-code).name}"
        return f"exit code {code}"

    for worker in workers:
        worker.process.join(timeout=1.0)  # it is dead or dying: reap it to learn its exit code
    return _worker_lost(", ".join(how(w.process.exitcode) for w in workers) or "exit code unknown")


class DaskExecutor:
    """--scheduler ADDRESS or --scheduler-file PATH: tasks submitted to a Dask distributed cluster."""

    def __init__(self, address: str | SchedulerFile, timeout_s: float = 10.0):
        option = "--scheduler-file" if isinstance(address, SchedulerFile) else "--scheduler"
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - a dependency
            raise SchedulerUnavailable(f"{option}: dask.distributed is not installed ({exc})") from None
        where: dict = {"address": address}
        if isinstance(address, SchedulerFile):  # read it first, so a bad file is one line naming it
            where = {"scheduler_file": str(address.path)}
            address = _scheduler_address(address.path)
        try:
            self.client = Client(**where, timeout=timeout_s)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise SchedulerUnavailable(
                f"{option}: no Dask scheduler answers at {address!r} ({type(exc).__name__}: {exc})"
            ) from None
        threads = sum(self.client.nthreads().values())
        self.workers = max(1, threads)

    def start(self, scenes: Sequence[ResolvedScene] = ()) -> None:
        pass  # the cluster's workers are running already; each loads the kernels with its first task

    def results(self, tasks: Iterable[Sequence[ResolvedScene]], trajectory_stride: int | None
                ) -> Iterator[list[RunResult]]:
        from distributed import as_completed

        futures = [self.client.submit(run_task, list(task), trajectory_stride, pure=False) for task in tasks]
        if not futures:
            return
        pending = set(futures)
        try:
            for future in as_completed(futures):
                pending.discard(future)
                output = future.result()
                future.release()  # the worker may forget the result now
                yield output
        finally:
            if pending:
                self.client.cancel(list(pending))

    def close(self) -> None:
        self.client.close()


def _scheduler_address(path: Path) -> str:
    """The address in a Dask scheduler file (JSON with an ``address`` entry, as
    ``Client(scheduler_file=...)`` reads it); ``SchedulerUnavailable`` naming the file otherwise."""
    try:
        info = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise SchedulerUnavailable(f"--scheduler-file: {path}: no such file (has the scheduler started?)") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise SchedulerUnavailable(f"--scheduler-file: {path}: not a Dask scheduler file ({exc})") from None
    address = info.get("address") if isinstance(info, dict) else None
    if not isinstance(address, str) or not address:
        raise SchedulerUnavailable(f"--scheduler-file: {path}: not a Dask scheduler file (no address in it)")
    return address


#: What :func:`open_executor` returns: ``start(scenes)``, ``results(tasks, stride)``, ``close()``.
Executor = InProcessExecutor | LokyExecutor | ForkExecutor | DaskExecutor

#: Values of ``pool`` in :func:`open_executor` (``--pool`` of ``drumsweep run``).
POOLS = ("auto", "fork", "loky")


def open_executor(jobs: int, scheduler: str | SchedulerFile | None = None, pool: str = "auto") -> Executor:
    """The executor for ``-j jobs`` / ``--scheduler`` (an address or a :class:`SchedulerFile`) /
    ``--pool``; call ``close()`` when done.

    ``pool`` picks how local workers start: "fork" (Linux), "loky" (fresh interpreters, any
    platform) or "auto" (fork on Linux when the calling process runs no other thread, else
    loky).
    """
    if pool not in POOLS:
        raise ConfigError(f"--pool: {pool!r} is not one of {', '.join(POOLS)}")
    if scheduler:
        return DaskExecutor(scheduler)
    if jobs <= 1:
        return InProcessExecutor()
    # auto takes loky where forking is not safe (``forking.fork_is_safe``: other threads)
    if pool == "fork" or (pool == "auto" and fork_is_safe()):
        if not fork_available():
            raise ConfigError("--pool fork: needs Linux; use --pool loky")
        return ForkExecutor(jobs)
    return LokyExecutor(jobs)
