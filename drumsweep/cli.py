"""The ``drumsweep`` command line: thin click commands over the library.

Exit codes (:func:`exit_code` is the one table from errors to them): 0 done, including a
sweep that finished with failed runs (results.csv lists them with status failed, and a
warning line counts them); 1 the work ran but failed: the run of a config without a sweep
ended failed, an output file could not be written (disk full, no permission, the folder
removed; the line names the path and how many runs are stored), a plot could not be drawn,
a worker process died; 2 bad input (config, key, value, missing file); 3 the output folder
is in use by another drumsweep run; 130 interrupted (Ctrl-C or SIGTERM; finished runs are
kept).
"""
from __future__ import annotations

import functools
import signal
import sys
from pathlib import Path

import click

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_LOCKED = 3
EXIT_INTERRUPTED = 130


class RunFailed(Exception):
    """The one run of a config without a sweep ended with status failed (it is stored, with
    its reason, in results.csv)."""


class CommandError(click.ClickException):
    """A command that cannot go on: one ``error: ...`` line per line of the message, and the
    exit code (bad input unless said otherwise)."""

    def __init__(self, message: str, exit_code: int = EXIT_BAD_INPUT):
        super().__init__(message)
        self.exit_code = exit_code

    def show(self, file=None) -> None:
        for line in self.format_message().splitlines():
            click.echo(f"error: {line}", err=True)


def exit_code(err: BaseException) -> int | None:
    """The exit code a library error ends a command with; None for anything else (a bug,
    shown with its traceback).  The one table from errors to exit codes."""
    from .config import ConfigError
    from .executor import WorkerLost
    from .plot import PlotError, PlotInputError
    from .scene import SceneError
    from .store import FolderLocked, StoreError, WriteFailed

    table = (  # the first match wins: a subclass before its base
        (KeyboardInterrupt, EXIT_INTERRUPTED),
        (FolderLocked, EXIT_LOCKED),
        ((ConfigError, SceneError, StoreError, PlotInputError), EXIT_BAD_INPUT),
        ((WorkerLost, PlotError, WriteFailed, RunFailed), EXIT_FAILED),
    )
    return next((code for kinds, code in table if isinstance(err, kinds)), None)


def friendly_errors(command):
    """Turn library errors into one-line messages and their exit codes (:func:`exit_code`),
    never a traceback."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except KeyboardInterrupt as err:
            click.echo("drumsweep: interrupted; finished runs are kept, rerun the same command to resume", err=True)
            sys.exit(exit_code(err))
        except Exception as err:
            code = exit_code(err)
            if code is None:
                raise
            raise CommandError(str(err), code) from None

    return wrapper


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def where_to_run(command):
    """The options of the commands that run sweeps: -o, -j, --scheduler, --scheduler-file, --pool."""
    for option in reversed((
        click.option("-o", "--outdir", type=click.Path(path_type=Path), default=None,
                     help="Output folder [default: out/<config name>]."),
        click.option("-j", "--jobs", type=click.IntRange(min=1), default=2, show_default=True,
                     help="Worker processes on this machine; for a config without a sweep, the threads of its "
                          "one run (a bed of 2000 particles or more; the same result with any number)."),
        click.option("--scheduler", metavar="ADDRESS", default=None,
                     help="Run on a Dask cluster instead, e.g. tcp://10.0.0.5:8786."),
        click.option("--scheduler-file", type=click.Path(dir_okay=False, path_type=Path), default=None,
                     help="Run on the Dask cluster whose scheduler wrote this JSON file (dask scheduler "
                          "--scheduler-file, dask-mpi, dask-jobqueue), e.g. $HOME/scheduler.json."),
        # executor.POOLS, spelled out so that `--help` does not import h5py and numba
        click.option("--pool", type=click.Choice(["auto", "fork", "loky"]), default="auto", show_default=True,
                     help="How local workers start: fork (Linux; ready at once, they inherit the loaded "
                          "kernels) or loky (fresh interpreters that import numba and load the kernels); "
                          "auto = fork on Linux."),
    )):
        command = option(command)
    return command


def _cluster(scheduler: str | None, scheduler_file: Path | None):
    """The Dask cluster of --scheduler / --scheduler-file (an address, a SchedulerFile), or None."""
    if scheduler and scheduler_file:
        raise CommandError("--scheduler and --scheduler-file: give one of them")
    if scheduler_file is not None:
        from .executor import SchedulerFile

        return SchedulerFile(scheduler_file)
    return scheduler


def config_argument(command):
    return click.argument("config", type=click.Path(path_type=Path))(command)


def _load(config_path: Path):
    from .config import load_config

    return load_config(config_path)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="drumsweep")
def main() -> None:
    """Map when particles in a rotating drum go centrifugal (DEM, after Ristow 1998).

    Units are SI throughout; drum speeds are in rad/s (the paper's "Hz" means rad/s).

    \b
    Typical session:
      drumsweep check configs/smoke.yaml      # validate, show dt, t_c and limits
      drumsweep run configs/smoke.yaml -o out/smoke
      drumsweep summary out/smoke
      drumsweep plot out/smoke
      drumsweep report out/smoke              # out/smoke/report.html
    """


@main.command()
@config_argument
@friendly_errors
def check(config: Path) -> None:
    """Validate CONFIG and print the resolved scene: dt, t_c, damping and stability limits.

    Nothing is run or written.  Exit code 2 names the bad key if the config is invalid.

    \b
    Example:
      drumsweep check configs/smoke.yaml
    """
    from .scene import describe, resolve
    from .search import plan

    cfg = _load(config)
    resolved = resolve(cfg.scene)
    search = plan(cfg) if cfg.sweep is not None else None  # before "valid": planning refuses swept values
    click.echo(f"{config}: valid ({cfg.name})")
    width = max(len(name) for name, _ in describe(resolved))
    for name, value in describe(resolved):
        click.echo(f"  {name:<{width}}  {value}")
    for line in search.describe() if search is not None else ():
        click.echo(f"  {'sweep':<{width}}  {line}")


@main.command()
@config_argument
@where_to_run
@click.option("--no-resume", is_flag=True, help="Recompute runs whose files already exist.")
@click.option("--progress/--no-progress", default=None, help="Progress bar [default: on a terminal].")
@click.option("--plot", "then_plot", is_flag=True,
              help="Then draw the figures in OUTDIR/figures, as `drumsweep plot OUTDIR` does (in this process: "
                   "the libraries are imported once).")
@friendly_errors
def run(config: Path, outdir: Path | None, jobs: int, scheduler: str | None, scheduler_file: Path | None,
        pool: str, no_resume: bool, progress: bool | None, then_plot: bool) -> None:
    """Run CONFIG: one scene, or the sweep its `sweep:` block describes.

    Writes OUTDIR/sweep.yaml, results.csv, summary.csv and runs/<run id>.h5 (H5MD),
    or runs.jsonl (one line per run) with output.trajectory: false.
    Finished runs are skipped when the command is repeated, so an interrupted sweep
    resumes where it stopped.

    Exit code 1 when the one run of a config without a sweep fails, or when an output
    file cannot be written (disk full, no permission, the folder removed: the runs
    stored so far are kept, and the same command resumes).  A sweep that finishes exits
    0 even if some of its runs failed: results.csv lists them with status failed and
    their failure_reason, and a warning line counts them.

    \b
    Examples:
      drumsweep run configs/smoke.yaml -o out/smoke
      drumsweep run configs/smoke.yaml -o out/smoke --plot
      drumsweep run configs/paper/fig3a.yaml -j 2
      drumsweep run big.yaml --scheduler tcp://scheduler:8786
      drumsweep run big.yaml --scheduler-file ~/scheduler.json
    """
    # SIGTERM before the sweep installs its own handler (while importing, validating) exits 130 too
    signal.signal(signal.SIGTERM, _raise_interrupt)
    cluster = _cluster(scheduler, scheduler_file)
    cfg = _load(config)
    from .store import WriteFailed
    from .sweep import execute

    outdir = outdir if outdir is not None else Path("out") / cfg.name
    try:
        report = execute(cfg, outdir, jobs=jobs, scheduler=cluster, progress=progress, resume=not no_resume,
                         pool=pool)
    except WriteFailed as err:
        stored = _stored_runs(outdir)
        fix = "make room (or fix the folder)" if outdir.is_dir() else "the folder is gone: check -o"
        raise WriteFailed(f"{err}; {stored} finished runs are stored in {outdir}; {fix} and run "
                          f"`drumsweep run {config} -o {outdir}` again to resume") from None
    click.echo(
        f"drumsweep: {report.runs_total} runs in {outdir} ({report.runs_done} computed, "
        f"{report.runs_skipped} resumed, {report.runs_failed} failed) in {report.wall_time_s:.2f} s"
    )
    if report.runs_failed and cfg.sweep is None:
        raise RunFailed(f"the run failed: {_failure_reason(outdir)} (status failed in {outdir / 'results.csv'})")
    if report.runs_failed:
        click.echo(f"drumsweep: warning: {report.runs_failed} of {report.runs_total} runs failed; results.csv "
                   f"lists them with status failed and failure_reason (`drumsweep report {outdir}` shows them)",
                   err=True)
    if then_plot:
        _draw(outdir)


def _stored_runs(outdir: Path) -> int:
    """Runs stored in an output folder (0 if it is gone or unreadable)."""
    from .store import OutputFolder, StoreError

    try:
        return len(OutputFolder(outdir).finished_run_ids()) if outdir.is_dir() else 0
    except (OSError, StoreError):
        return 0


def _failure_reason(outdir: Path) -> str:
    """The failure_reason of the failed runs in results.csv (first one), or "unknown"."""
    from .store import OutputFolder, StoreError, load_results

    try:
        results = load_results(OutputFolder(outdir))
    except (OSError, StoreError):
        return "unknown reason"
    reasons = [str(r) for r in results.loc[results["status"] != "ok", "failure_reason"] if str(r)]
    return reasons[0] if reasons else "unknown reason"


@main.command()
@config_argument
@where_to_run
@click.option("--progress/--no-progress", default=None,
              help="Progress bar with the best loss [default: on a terminal].")
@friendly_errors
def calibrate(config: Path, outdir: Path | None, jobs: int, scheduler: str | None, scheduler_file: Path | None,
              pool: str, progress: bool | None) -> None:
    """Fit the parameters of CONFIG's `calibrate:` block to its target table.

    Each evaluation runs the target's points with candidate parameters (a sweep folder in
    OUTDIR/evaluations/); the loss is the weighted sum of squared residuals.  Writes
    calibration.csv (one row per evaluation), calibration.yaml (best parameters, standard
    errors, residuals), fit.csv, best.yaml (loadable by `drumsweep run`) and the figures.
    Rerunning the same command continues an interrupted calibration.

    \b
    Examples:
      drumsweep calibrate configs/calibrate_synthetic.yaml -o out/calibrate
      drumsweep summary out/calibrate
      drumsweep run out/calibrate/best.yaml -o out/best
    """
    signal.signal(signal.SIGTERM, _raise_interrupt)
    cfg = _load(config)
    from .calibrate import run_calibration
    from .plot import make_calibration_figures

    outdir = outdir if outdir is not None else Path("out") / cfg.name
    report = run_calibration(cfg, config.parent, outdir, jobs=jobs, scheduler=_cluster(scheduler, scheduler_file),
                             progress=progress, pool=pool)
    make_calibration_figures(outdir, outdir / "figures")
    values = ", ".join(
        f"{name} = {value:.6g}" + (f" +- {report.standard_error[name]:.2g}" if name in report.standard_error else "")
        if isinstance(value, float) else f"{name} = {value}" for name, value in report.best.items())
    click.echo(f"drumsweep: calibration in {outdir}: {report.evaluations} evaluations ({report.computed} computed, "
               f"{report.reused} reused) in {report.wall_time_s:.2f} s; best {values}, loss {report.loss:.6g}")
    for note in report.notes:
        click.echo(f"  note: {note}")


# bench.SECTIONS, spelled out so that `--help` does not import numba
BENCH_SECTIONS = ("work-precision", "stability", "early-stop", "performance")


@main.command()
@click.option("--quick", is_flag=True, help="Small grids and few repeats (about 3 minutes; a CI smoke test, "
              "not the published numbers).")
@click.option("--only", "sections", multiple=True, type=click.Choice(BENCH_SECTIONS), metavar="SECTION",
              help=f"Run only this section; repeatable [default: all of {', '.join(BENCH_SECTIONS)}].")
@click.option("--out", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path),
              default=Path("docs/benchmarks.md"), show_default=True,
              help="Markdown report; a relative path is taken from the current directory (run it in the "
                   "repository to update the published report); '-' prints it instead.")
@click.option("--figures", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for bench_*.png [default: figures/ next to --out; none with --out -].")
@click.option("--repeats", type=click.IntRange(min=1), default=3, show_default=True,
              help="Timing repeats of the work-precision runs; the minimum is reported.")
@click.option("--json", "json_path", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the raw results as JSON.")
@friendly_errors
def bench(quick: bool, sections: tuple[str, ...], out: Path, figures: Path | None, repeats: int,
          json_path: Path | None) -> None:
    """Measure run time against error, stability limits, early stops and ns per step.

    Writes a Markdown report (every finding computed from the measured numbers) and its
    figures.  A full run takes several minutes on 2 cores; --quick is a smoke test.

    \b
    Examples:
      drumsweep bench                                  # docs/benchmarks.md, docs/figures/bench_*.png
      drumsweep bench --quick --out /tmp/bench.md      # /tmp/figures/bench_*.png
      drumsweep bench --only stability --out -         # one section to the terminal
    """
    import json

    from . import bench as benchmarks
    from .bench.markdown import jsonable

    to_stdout = str(out) == "-"
    if figures is None and not to_stdout:
        figures = out.parent / "figures"
    chosen = [s for s in BENCH_SECTIONS if s in sections] if sections else list(BENCH_SECTIONS)
    command = "drumsweep bench" + (" --quick" if quick else "") + "".join(f" --only {s}" for s in sections)
    results = benchmarks.run(chosen, quick=quick, repeats=repeats)
    if json_path is not None:  # before the report, so that the measurements survive a failing report
        json_path.write_text(json.dumps(jsonable(results), indent=1))
    text = benchmarks.write(results, None if to_stdout else out, figures, command)
    if to_stdout:
        click.echo(text, nl=False)


#: ``drumsweep plot``'s defaults: the image format, and how many representative runs get figures.
FIGURE_FORMAT = "png"
RUN_FIGURE_SETS = 4


def _times(ctx, param, value: str | None) -> list[float] | None:
    if value is None:
        return None
    try:
        times = [float(part) for part in value.split(",") if part.strip()]
    except ValueError:
        raise click.BadParameter(f"{value!r}: give times in seconds separated by commas, e.g. 0,0.5,2") from None
    if not times or any(t < 0 for t in times):
        raise click.BadParameter(f"{value!r}: give non-negative times in seconds, e.g. 0,0.5,2")
    return times


@main.command()
@click.argument("path", type=click.Path(path_type=Path))
@click.option("-o", "--outdir", type=click.Path(path_type=Path), default=None,
              help="Folder for the figures [default: OUTDIR/figures].")
@click.option("--format", "fmt", type=click.Choice(["png", "pdf", "svg"]), default=FIGURE_FORMAT, show_default=True,
              help="Image format.")
@click.option("--column", default=None,
              help="Outcome column of a grid map [default: centrifugal, or mean_phi_deg when no run is].")
@click.option("--runs", "run_limit", type=click.IntRange(min=0), default=RUN_FIGURE_SETS, show_default=True,
              help="Per-run figures for up to this many representative runs.")
@click.option("--times", callback=_times, default=None, metavar="T1,T2,...",
              help="Snapshot times [s] [default: start, middle and end of the run].")
@friendly_errors
def plot(path: Path, outdir: Path | None, fmt: str, column: str | None, run_limit: int,
         times: list[float] | None) -> None:
    """Draw the figures that fit a sweep folder, or the per-run figures of one run file.

    critical_omega: the regime map Omega_c(mu_w); critical_n: N_c(mu_w) per mu with the seed
    spread; grid: a map (or lines) of one outcome column; hysteresis: omega_up and omega_down
    against the ramp rate, and per mu_w the loop of the riding state against Omega(t).  Every kind also gets phi(t),
    phase space and drum snapshots of a few representative runs that stored a trajectory.
    A calibration folder gets the target against the best fit and the loss history.

    \b
    Examples:
      drumsweep plot out/fig3a
      drumsweep plot out/fig2b --column mean_phi_deg --format pdf
      drumsweep plot out/fig5/runs/0123456789abcdef.h5 --times 0,0.5,1.5
    """
    _draw(path, outdir, fmt, column, run_limit, times)


def _draw(path: Path, outdir: Path | None = None, fmt: str = FIGURE_FORMAT, column: str | None = None,
          run_limit: int = RUN_FIGURE_SETS, times: list[float] | None = None) -> None:
    """``drumsweep plot PATH`` (the defaults are its options')."""
    from .analysis import load_run, load_sweep
    from .calibrate import is_calibration_folder
    from .plot import default_figure_dir, make_calibration_figures, make_figures, make_run_figures

    figdir = outdir if outdir is not None else default_figure_dir(path)
    if is_calibration_folder(path):
        written = make_calibration_figures(path, figdir, fmt)
    elif path.suffix == ".h5":
        written = make_run_figures(load_run(path), figdir, fmt, times)
    else:
        written = make_figures(load_sweep(path), figdir, fmt, column=column, run_limit=run_limit, times=times)
    for figure in written:
        click.echo(f"  {figure}")
    click.echo(f"drumsweep: wrote {len(written)} figures to {figdir}")


@main.command()
@click.argument("outdir", type=click.Path(path_type=Path))
@click.option("--format", "fmt", type=click.Choice(["table", "csv", "markdown"]), default="table",
              show_default=True, help="Aligned text, CSV or a Markdown table.")
@click.option("--digits", type=click.IntRange(1, 17), default=None,
              help="Round numbers to this many significant digits [default: exactly as in summary.csv].")
@friendly_errors
def summary(outdir: Path, fmt: str, digits: int | None) -> None:
    """Print the summary of a sweep folder: Omega_c and regime per mu_w, N_c per (mu, mu_w),
    omega_up / omega_down per (mu_w, rate), or a grid's main outcomes (one scene: its outcome);
    of a calibration folder: the best parameters with their standard errors and the residual
    per target point.

    Numbers are printed exactly as summary.csv holds them unless --digits rounds them;
    --format csv prints summary.csv itself.

    \b
    Examples:
      drumsweep summary out/fig3a
      drumsweep summary out/fig6b --format markdown --digits 4
      drumsweep summary out/calibrate
    """
    from .analysis import load_sweep, summary_text
    from .calibrate import is_calibration_folder

    if is_calibration_folder(outdir):
        from .calibrate import calibration_summary_text as calibration_text
        from .calibrate import load_calibration

        click.echo(calibration_text(load_calibration(outdir), fmt, digits), nl=False)
        return
    click.echo(summary_text(load_sweep(outdir), fmt, digits), nl=False)


@main.command()
@click.argument("outdir", type=click.Path(path_type=Path))
@friendly_errors
def report(outdir: Path) -> None:
    """Write OUTDIR/report.html: one self-contained page about a sweep folder.

    The summary table, the figures of `drumsweep plot`, the failed runs and their
    reasons, run-time statistics (runs, wall time, its distribution per run, stop
    reasons) and provenance (config, version, commit, machine).  Figures are embedded
    (base64 PNG) and nothing is fetched: the page can be mailed or archived alone.

    \b
    Example:
      drumsweep report out/smoke        # then open out/smoke/report.html
    """
    from .report import write_report

    path = write_report(outdir)
    click.echo(f"drumsweep: wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")


@main.command()
@click.argument("run_file", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), default=None,
              help="GIF to write [default: OUTDIR/figures/run_<id>.gif].")
@click.option("--stride", type=click.IntRange(min=1), default=None,
              help="Show every STRIDE-th stored sample [default: as many as --max-frames allows].")
@click.option("--max-frames", type=click.IntRange(min=2), default=200, show_default=True,
              help="Cap on the number of frames (the stride is raised to stay below it).")
@click.option("--fps", type=click.IntRange(min=1, max=100), default=20, show_default=True,
              help="Frames per second of the GIF.")
@click.option("--dpi", type=click.IntRange(min=30, max=400), default=100, show_default=True,
              help="Resolution [dots per inch] of the 2.7 in wide frames.")
@friendly_errors
def animate(run_file: Path, output: Path | None, stride: int | None, max_frames: int, fps: int, dpi: int) -> None:
    """Animate one run file as a GIF: particles, the turning wall (marks on the rim), time stamp.

    \b
    Examples:
      drumsweep animate out/fig5/runs/0123456789abcdef.h5 -o run.gif
      drumsweep animate run.h5 -o run.gif --stride 5 --max-frames 100 --fps 15
    """
    from .analysis import load_run
    from .animate import animate_run
    from .plot import default_figure_dir

    run = load_run(run_file)
    output = output if output is not None else default_figure_dir(run_file) / f"run_{run.run_id}.gif"
    if output.suffix.lower() != ".gif":
        raise CommandError(f"--output {output}: the animation is a GIF; give a file name ending in .gif")
    info = animate_run(run, output, stride=stride, max_frames=max_frames, fps=fps, dpi=dpi)
    note = f" (stride raised from {stride} to stay within {max_frames} frames)" if info.stride_raised else ""
    click.echo(f"drumsweep: wrote {info.path}: {info.frames} frames (stride {info.stride} samples), "
               f"t = {info.start_s:g} to {info.end_s:g} s{note}")


if __name__ == "__main__":  # pragma: no cover
    main()
