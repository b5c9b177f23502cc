"""Running a sweep: fan the rounds of a search out to workers and write the output folder.

``execute(config, outdir, jobs, scheduler, progress, resume, pool)`` is what ``drumsweep run``
calls.  Contract: the search (``drumsweep.search``) decides which runs a config needs; this
module runs them, round by round, and owns everything with side effects while they run:
skipping what is on disk, handing the rest to the workers, writing each result, the progress
display, and stopping cleanly on Ctrl-C / SIGTERM.

Runs are identified by ``ResolvedScene.run_id`` (a hash of the resolved physics).  A run
already stored in the folder (``store.OutputFolder.finished_run_ids``) is not recomputed
(resume): its outcome row is read back, and the search takes the same path as it did the
first time.

Output (through ``drumsweep.store``, the only module that writes): sweep.yaml, results.csv,
summary.csv and runs/<run_id>.h5, or without trajectories one runs.jsonl; see
:func:`execute`.  Workers compute and encode (``drumsweep.executor``); the parent writes each
task's runs as soon as its results arrive (run files one by one, run-table lines in one
append) and records them in the same interrupt-deferred section, and rewrites results.csv
and summary.csv atomically at most every ``TABLE_FLUSH_S`` seconds and at the end (also
after Ctrl-C / SIGTERM).
"""
from __future__ import annotations

import contextlib
import math
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import compilation, store
from .config import Config, ConfigError
from .executor import ENCODED_KEY, EXCEPTION_KEY, Executor, make_tasks, open_executor, run_task
from .progress import Progress
from .scene import ResolvedScene
from .search import PlannedRun, Search, check_trajectory_memory, plan, sweep_record, trajectory_stride

#: results.csv / summary.csv are rewritten at most this often while runs finish [s].
TABLE_FLUSH_S = 2.0
#: Without a TTY, a progress line goes to stderr at most this often [s].
PLAIN_PROGRESS_S = 10.0
#: An interrupt swallowed by a callback is raised again after this delay [s].
INTERRUPT_RETRY_S = 0.01


@dataclass
class SweepResult:
    """What one ``execute`` did.

    ``runs_total`` distinct runs of the sweep; ``runs_done`` computed by this call;
    ``runs_skipped`` read back from existing run files (resume); ``runs_failed`` runs of the
    sweep with status "failed" (computed now or read back); ``wall_time_s`` of the call.
    """

    outdir: Path
    runs_total: int
    runs_done: int
    runs_skipped: int
    runs_failed: int
    wall_time_s: float


class _Tables:
    """results.csv and summary.csv of a running sweep, rewritten atomically now and then."""

    def __init__(self, folder: store.OutputFolder, search: Search):
        self.folder, self.search = folder, search
        self.rows: dict[tuple, dict[str, Any]] = {}
        self.dirty = False
        self.last = -math.inf

    def add(self, run: PlannedRun, outcome: dict[str, Any]) -> None:
        key = (_sort_key(run.params.get(c) for c in self.search.parameter_columns), run.run_id)
        self.rows[key] = {"run_id": run.run_id, **run.params, **outcome}
        self.dirty = True

    def flush(self, force: bool = False) -> None:
        """Rewrite both tables if rows changed and ``TABLE_FLUSH_S`` passed; always if ``force``
        (the search may have advanced without a new row: its last round decides the summary).
        """
        now = time.monotonic()
        if not force and (not self.dirty or now - self.last < TABLE_FLUSH_S):
            return
        rows = [self.rows[key] for key in sorted(self.rows)]
        store.write_results(self.folder, rows, list(self.search.parameter_columns))
        store.write_summary(self.folder, self.search.summary_rows())
        self.dirty, self.last = False, time.monotonic()


def _sort_key(values) -> tuple:
    """A total order over mixed parameter values (None < numbers < text)."""
    key = []
    for value in values:
        if value is None:
            key.append((0, 0))
        elif isinstance(value, (int, float)):
            key.append((1, float(value)))
        else:
            key.append((2, str(value)))
    return tuple(key)


class _Interrupts:
    """In the main thread, SIGTERM and Ctrl-C raise KeyboardInterrupt, except inside
    :meth:`deferred` sections, where the interrupt waits until the section ends.

    Writing a run file and recording its row is one such section: an interrupt between the
    two would leave a file on disk that results.csv does not list.  A KeyboardInterrupt
    raised while Python runs a weakref callback or ``__del__`` is printed and swallowed
    ("Exception ignored in ...").  Such a lost interrupt reaches ``sys.unraisablehook``; it is
    then raised again from a one-shot SIGALRM a moment later, so an interrupt is never lost.
    Everything is restored on exit.
    """

    def __init__(self) -> None:
        self.depth = 0
        self.pending: int | None = None

    def _raise(self, signum, frame) -> None:
        if self.depth:
            self.pending = signum
            return
        raise KeyboardInterrupt(f"signal {signum}")

    @contextlib.contextmanager
    def deferred(self):
        self.depth += 1
        try:
            yield
        finally:
            self.depth -= 1
        if not self.depth and self.pending is not None:
            signum, self.pending = self.pending, None
            raise KeyboardInterrupt(f"signal {signum}")

    @contextlib.contextmanager
    def installed(self):
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        previous_hook = sys.unraisablehook

        def unraisable(info):
            if isinstance(info.exc_value, KeyboardInterrupt):
                signal.setitimer(signal.ITIMER_REAL, INTERRUPT_RETRY_S)
                return
            previous_hook(info)

        previous = {signum: signal.signal(signum, self._raise)
                    for signum in (signal.SIGTERM, signal.SIGALRM)}
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # leave a caller's own handler
            previous[signal.SIGINT] = signal.signal(signal.SIGINT, self._raise)
        sys.unraisablehook = unraisable
        try:
            yield self
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            sys.unraisablehook = previous_hook
            for signum, handler in previous.items():
                signal.signal(signum, handler)


def execute(config: Config, outdir: Path, jobs: int = 2, scheduler: str | None = None,
            progress: bool | None = None, resume: bool = True, pool: str = "auto",
            executor: Executor | None = None) -> SweepResult:
    """Run ``config`` (its sweep, or its one scene) into the output folder ``outdir``.

    Writes sweep.yaml (:func:`sweep_record`), results.csv (one row per run: run_id, the swept
    parameters, every ``OUTCOME_COLUMNS`` key; rows sorted by the parameters, then run_id),
    summary.csv (one row per mu_w, per (mu, mu_w), per grid point, or the one run) and
    runs/<run_id>.h5 (``output.trajectory: false``: runs.jsonl).  ``jobs`` local worker processes
    (1: in this process; a config without a sweep runs its one scene here, on ``jobs`` of numba's
    threads if it is a big bed, ``engine.run_threads``) or the Dask scheduler at ``scheduler``;
    ``progress`` None = bar on a TTY,
    plain lines otherwise; ``resume`` False recomputes runs whose files exist (and replaces the files); ``pool``
    how local workers start (``executor.open_executor``: "auto", "fork", "loky").  An open
    ``executor`` (from ``open_executor``) is used instead of ``jobs``/``scheduler``/``pool`` and left
    open, so a caller that runs many small sweeps (``calibrate``) starts its workers once.

    Raises ``ConfigError``/``SceneError`` before anything is written (bad input, including an
    unreachable scheduler: ``executor.SchedulerUnavailable``), ``store.FolderLocked`` if
    another process holds the folder.  On KeyboardInterrupt or SIGTERM the pool is stopped,
    the tables are rewritten for what is done and the KeyboardInterrupt propagates with the
    partial report as its ``sweep_result`` attribute.
    """
    began = time.perf_counter()
    outdir = Path(outdir)
    if jobs < 1:
        raise ConfigError(f"-j/--jobs: must be at least 1, got {jobs}")
    folder = store.OutputFolder(outdir)
    with contextlib.ExitStack() as stack:
        interrupts = stack.enter_context(_Interrupts().installed())
        # Order: plan (nothing is written before planning has validated every run of the first
        # round), then start the workers: ``start`` first compiles (or loads) in the parent the
        # kernel paths the first round's scenes use, and only those, so numba's on-disk cache is
        # filled once; forked workers inherit the code, loky ones load it from the cache.
        executor_given = executor
        if executor is None:
            executor = open_executor(jobs, scheduler, pool)  # an unreachable scheduler raises here
            stack.callback(executor.close)
        search = plan(config)
        if config.sweep is not None:  # one scene runs in the parent: no pool needed
            executor.start([run.scene for run in search.next_round()])
        stride = trajectory_stride(config)
        check_trajectory_memory(search.next_round(), stride)
        record = sweep_record(config, search, stride)

        stack.enter_context(folder.lock())
        folder.ensure(runs=stride is not None)
        finished = folder.finished_run_ids() if resume else set()
        store.write_yaml(folder.sweep_yaml, record)
        sweep = _Running(search=search, folder=folder, finished=finished, stride=stride,
                         tables=_Tables(folder, search),
                         bar=Progress(search.runs_estimate(), progress, "run", "drumsweep", PLAIN_PROGRESS_S),
                         interrupts=interrupts, began=began,
                         threads=jobs if config.sweep is None and not scheduler and executor_given is None else 1)
        try:
            _run_rounds(sweep, executor)
        except BaseException as exc:
            with contextlib.suppress(Exception):
                sweep.tables.flush(force=True)
            sweep.bar.close()
            if isinstance(exc, KeyboardInterrupt):
                exc.sweep_result = sweep.result(outdir)
            raise
        sweep.tables.flush(force=True)
        sweep.bar.close()
    return sweep.result(outdir)


@dataclass
class _Running:
    """One sweep while it runs: what it needs to go on and what it has done so far."""

    search: Search
    folder: store.OutputFolder
    finished: set[str]  # run ids with a file in the folder (not recomputed); shrinks if one is unreadable
    stride: int | None  # stored trajectory stride of every run file
    tables: _Tables
    bar: Progress
    interrupts: _Interrupts
    began: float  # time.perf_counter() when execute began
    threads: int = 1  # numba's threads of a round of one run (a config without a sweep), in this process
    outcomes: dict[str, dict[str, Any]] = field(default_factory=dict)  # run_id -> outcome of every run seen
    done: int = 0  # runs computed
    skipped: int = 0  # runs read back from their files
    reported_exception: bool = False  # a run that raised has been printed (the first one only)

    def result(self, outdir: Path) -> SweepResult:
        return SweepResult(
            outdir=outdir, runs_total=len(self.outcomes), runs_done=self.done, runs_skipped=self.skipped,
            runs_failed=sum(o.get("status") != "ok" for o in self.outcomes.values()),
            wall_time_s=time.perf_counter() - self.began,
        )


def _run_rounds(sweep: _Running, executor) -> None:
    """Plan, skip what is on disk, compute the rest, write each run as it arrives; repeat."""
    while True:
        planned = sweep.search.next_round()
        if not planned:
            return
        waiting, to_run = _resume_round(sweep, planned)
        # a round may need a kernel path the first did not (critical N reaching N = 1 or N > 1):
        # the parent compiles it once and writes the cache before the workers need it
        compilation.ensure_compiled(to_run, threads=sweep.threads)
        tasks = make_tasks(to_run, executor.workers)
        # the one run of a config without a sweep may use threads (a big bed): here, not in a worker
        results = (_threaded_run(tasks[0], sweep.stride, sweep.threads) if sweep.threads > 1 and len(tasks) == 1
                   else executor.results(tasks, sweep.stride))
        with contextlib.closing(results) as results:
            for batch in results:
                with sweep.interrupts.deferred():  # a run on disk is a row in results.csv
                    _write_batch(sweep, batch, waiting)
                del batch
                sweep.tables.flush()
        if waiting:  # an executor that lost results would otherwise loop forever
            raise RuntimeError(f"{len(waiting)} runs of this round came back from no worker")


def _threaded_run(task: list[ResolvedScene], stride: int | None, threads: int):
    """``executor.results`` of one task run here on ``threads`` of numba's threads (``executor.run_task``)."""
    yield run_task(task, stride, threads)


def _resume_round(sweep: _Running, planned: list[PlannedRun]) -> tuple[dict[str, list[PlannedRun]],
                                                                       list[ResolvedScene]]:
    """Record the round's runs that are known (seen, or read back from their file: resume);
    return the others by run id and the scenes to compute (each run id once)."""
    search, outcomes = sweep.search, sweep.outcomes
    waiting: dict[str, list[PlannedRun]] = {}
    to_run: list[ResolvedScene] = []
    resumed = 0
    for run in planned:
        rid = run.run_id
        if rid not in outcomes and rid in sweep.finished and rid not in waiting:
            try:
                row = store.read_outcome(sweep.folder.run_path(rid))
            except store.StoreError:
                sweep.finished.discard(rid)  # unreadable after all: compute it again
            else:
                row.pop("run_id", None)
                outcomes[rid] = row
                sweep.skipped += 1
                resumed += 1
        if rid in outcomes:
            search.record(run, outcomes[rid])
            sweep.tables.add(run, outcomes[rid])
        else:
            if rid not in waiting:
                to_run.append(run.scene)
            waiting.setdefault(rid, []).append(run)
    sweep.bar.set_total(search.runs_estimate())
    sweep.bar.update(resumed, computed=False)
    return waiting, to_run


def _write_batch(sweep: _Running, batch: list, waiting: dict[str, list[PlannedRun]]) -> None:
    """Write a task's runs (run files one by one, or run-table lines in one append) and record them."""
    if sweep.stride is None:  # no trajectories: the batch's lines of runs.jsonl in one append
        store.append_run_records(sweep.folder, [r.extra.pop(ENCODED_KEY) for r in batch
                                                if r.extra.get(EXCEPTION_KEY) is None])
    for result in batch:
        exception = result.extra.get(EXCEPTION_KEY)
        if exception is None:
            if sweep.stride is not None:
                store.write_run_bytes(sweep.folder, result.run_id, result.extra.pop(ENCODED_KEY))
        elif not sweep.reported_exception:
            sweep.reported_exception = True
            print(f"drumsweep: run {result.run_id} raised (not stored, a rerun retries it):\n{exception}",
                  file=sys.stderr)
        result.trajectory = None  # written: drop the arrays
        outcome = result.outcome
        sweep.outcomes[result.run_id] = outcome
        sweep.done += 1
        for run in waiting.pop(result.run_id, ()):
            sweep.search.record(run, outcome)
            sweep.tables.add(run, outcome)
        sweep.bar.update(1)
