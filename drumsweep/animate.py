"""An animated GIF of one run: the particles in the drum, the wall's rotation visible
through marks on the rim (the red one starts at the bottom), and a time stamp.

Built with matplotlib's ``FuncAnimation`` and ``PillowWriter`` on a pyplot-free Agg figure,
so no display is needed.  The stored trajectory is shown every ``stride``-th sample; the
number of frames is capped (``max_frames``) by raising the stride, because a GIF of
thousands of frames is large and slow to open.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .analysis import RunData, load_run

#: Default cap on the number of frames of one animation.
MAX_FRAMES = 200
#: Default frames per second of the GIF.
FPS = 20


@dataclass(frozen=True)
class AnimationInfo:
    """What :func:`animate_run` wrote: the file, its frames, the sample stride and the time shown [s]."""

    path: Path
    frames: int
    stride: int
    start_s: float
    end_s: float
    stride_raised: bool


def frame_indices(samples: int, stride: int | None = None, max_frames: int = MAX_FRAMES) -> tuple[list[int], bool]:
    """Sample indices to show, and whether the stride had to be raised to stay within ``max_frames``.

    ``stride`` None picks the smallest stride that fits.  The last sample is always shown.
    """
    if samples < 1:
        raise ValueError("the trajectory has no samples")
    if max_frames < 2:
        raise ValueError(f"max_frames must be at least 2, got {max_frames}")
    wanted = 1 if stride is None else int(stride)
    if wanted < 1:
        raise ValueError(f"stride must be a positive integer, got {stride}")
    needed = max(1, math.ceil((samples - 1) / (max_frames - 1)))
    raised = stride is not None and needed > wanted
    step = max(wanted, needed)
    indices = list(range(0, samples, step))
    if indices[-1] != samples - 1:
        indices.append(samples - 1)
    return indices, raised


def animate_run(run: RunData | str | Path, out: str | Path, *, stride: int | None = None,
                max_frames: int = MAX_FRAMES, fps: int = FPS, dpi: int = 100, marks: int = 8) -> AnimationInfo:
    """Write a GIF of ``run`` (a run file or :class:`RunData`) to ``out``.

    ``stride`` shows every stride-th stored sample (None: as many as ``max_frames`` allows);
    ``fps`` frames per second; ``marks`` ticks on the rim turn with the drum.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    from .plot import COLUMN_WIDTH_IN, draw_drum, new_figure, paper_style, update_drum

    run = run if isinstance(run, RunData) else load_run(run)
    traj = run.require_trajectory()
    indices, raised = frame_indices(len(traj.time), stride, max_frames)
    out = Path(out)
    if out.suffix.lower() != ".gif":
        raise ValueError(f"{out}: the animation is written as GIF; give a file name ending in .gif")
    out.parent.mkdir(parents=True, exist_ok=True)
    with paper_style():
        fig, ax = new_figure((0.8 * COLUMN_WIDTH_IN, 0.82 * COLUMN_WIDTH_IN))
        fig.set_layout_engine(None)
        fig.subplots_adjust(left=0.02, right=0.98, bottom=0.08, top=0.9)
        artists = draw_drum(ax, run, indices[0], marks=marks)
        ax.set_title(run.label, fontsize=6.5)

        def update(frame: int):
            return update_drum(artists, run, indices[frame])

        animation = FuncAnimation(fig, update, frames=len(indices), blit=False)
        tmp = out.with_name(f".{out.name}.tmp.gif")
        try:
            animation.save(tmp, writer=PillowWriter(fps=fps), dpi=dpi)
            tmp.replace(out)
        finally:
            tmp.unlink(missing_ok=True)
    step = indices[1] - indices[0] if len(indices) > 1 else 1
    return AnimationInfo(path=out, frames=len(indices), stride=step, start_s=float(traj.time[indices[0]]),
                         end_s=float(traj.time[indices[-1]]), stride_raised=raised)
