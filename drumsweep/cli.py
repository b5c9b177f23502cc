"""The ``drumsweep`` command line: thin click commands over the library.

Exit codes: 0 done; 1 the work ran but failed (e.g. a plot could not be drawn);
2 bad input (config, key, value, missing file); 3 the output folder is in use by another
drumsweep run; 130 interrupted (Ctrl-C or SIGTERM; finished runs are kept).
"""
from __future__ import annotations

import functools
import sys
from pathlib import Path

import click

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_LOCKED = 3
EXIT_INTERRUPTED = 130


class BadInput(click.ClickException):
    exit_code = EXIT_BAD_INPUT

    def show(self, file=None) -> None:
        for line in self.format_message().splitlines():
            click.echo(f"error: {line}", err=True)


def friendly_errors(command):
    """Turn library errors into one-line messages and meaningful exit codes (never a traceback)."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        from .config import ConfigError
        from .scene import SceneError

        try:
            from .store import FolderLocked, StoreError
        except ImportError:  # pragma: no cover - store is part of the package
            FolderLocked = StoreError = ()  # type: ignore[assignment]
        try:
            return command(*args, **kwargs)
        except (ConfigError, SceneError) as err:
            raise BadInput(str(err)) from None
        except FolderLocked as err:
            click.echo(f"error: {err}", err=True)
            sys.exit(EXIT_LOCKED)
        except StoreError as err:
            raise BadInput(str(err)) from None
        except KeyboardInterrupt:
            click.echo("drumsweep: interrupted; finished runs are kept, rerun the same command to resume", err=True)
            sys.exit(EXIT_INTERRUPTED)

    return wrapper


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

    cfg = _load(config)
    resolved = resolve(cfg.scene)
    click.echo(f"{config}: valid ({cfg.name})")
    width = max(len(name) for name, _ in describe(resolved))
    for name, value in describe(resolved):
        click.echo(f"  {name:<{width}}  {value}")
    if cfg.sweep is not None:
        for key, value in cfg.sweep.model_dump().items():
            click.echo(f"  {'sweep.' + key:<{width}}  {value}")


@main.command()
@config_argument
@click.option("-o", "--outdir", type=click.Path(path_type=Path), default=None,
              help="Output folder [default: out/<config name>].")
@click.option("-j", "--jobs", type=click.IntRange(min=1), default=2, show_default=True,
              help="Worker processes on this machine.")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="Run on a Dask cluster instead, e.g. tcp://10.0.0.5:8786.")
@click.option("--no-resume", is_flag=True, help="Recompute runs whose files already exist.")
@click.option("--progress/--no-progress", default=None, help="Progress bar [default: on a terminal].")
@friendly_errors
def run(config: Path, outdir: Path | None, jobs: int, scheduler: str | None, no_resume: bool,
        progress: bool | None) -> None:
    """Run CONFIG: one scene, or the sweep its `sweep:` block describes.

    Writes OUTDIR/sweep.yaml, results.csv, summary.csv and runs/<run id>.h5 (H5MD).
    Finished runs are skipped when the command is repeated, so an interrupted sweep
    resumes where it stopped.

    \b
    Examples:
      drumsweep run configs/smoke.yaml -o out/smoke
      drumsweep run configs/paper/fig3a.yaml -j 2
      drumsweep run big.yaml --scheduler tcp://scheduler:8786
    """
    cfg = _load(config)
    from .sweep import execute

    outdir = outdir if outdir is not None else Path("out") / cfg.name
    report = execute(cfg, outdir, jobs=jobs, scheduler=scheduler, progress=progress, resume=not no_resume)
    click.echo(
        f"drumsweep: {report.runs_total} runs in {outdir} ({report.runs_done} computed, "
        f"{report.runs_skipped} resumed, {report.runs_failed} failed) in {report.wall_time_s:.1f} s"
    )


@main.command(context_settings={"ignore_unknown_options": True, "allow_extra_args": True})
@click.argument("args", nargs=-1, type=click.UNPROCESSED)
def bench(args: tuple[str, ...]) -> None:
    """Measure run time against error, stability limits and ns per step; write docs/benchmarks.md.

    Options are passed to the benchmark (see `drumsweep bench --help-bench`), e.g. --quick.

    \b
    Examples:
      drumsweep bench --quick
      drumsweep bench --out docs/benchmarks.md
    """
    from .bench import main as bench_main

    arguments = ["--help" if a == "--help-bench" else a for a in args]
    sys.exit(bench_main(arguments))


if __name__ == "__main__":  # pragma: no cover
    main()
