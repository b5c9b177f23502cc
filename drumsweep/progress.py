"""Progress of long work on the terminal: a tqdm bar on a TTY, otherwise a plain stderr line now and then."""
from __future__ import annotations

import sys
import time


class Progress:
    """Counts finished items of ``total`` (``unit``, e.g. "run"), shown as ``desc``.

    ``enabled`` None: a bar on a TTY, plain lines otherwise; False: silent; True: a bar.  A
    plain line goes to stderr at most every ``interval`` seconds: the count, the rate of the
    items computed (not those read back) and the time left, or the text the caller gives.
    """

    def __init__(self, total: int, enabled: bool | None, unit: str, desc: str, interval: float):
        tty = sys.stderr.isatty()
        self.mode = "off" if enabled is False else ("bar" if enabled or tty else "plain")
        self.unit, self.desc, self.interval = unit, desc, interval
        self.total, self.done, self.computed = total, 0, 0
        self.began = time.monotonic()
        self.last_line = self.began
        self.bar = None
        if self.mode == "bar":
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit=unit, desc=desc, file=sys.stderr, dynamic_ncols=True, smoothing=0.05)

    def set_total(self, total: int) -> None:
        self.total = max(total, self.done)
        if self.bar is not None and self.bar.total != self.total:
            self.bar.total = self.total
            self.bar.refresh()

    def update(self, n: int = 1, computed: bool = True, status: str = "", line: str | None = None) -> None:
        """``n`` more items done (``computed`` or read back); ``status`` goes on the bar,
        ``line`` replaces the plain line's counts."""
        if n <= 0:
            return
        self.done += n
        self.computed += n if computed else 0
        self.set_total(self.total)
        if self.bar is not None:
            if status:
                self.bar.set_postfix_str(status, refresh=False)
            self.bar.update(n)
        elif self.mode == "plain" and time.monotonic() - self.last_line >= self.interval:
            self._line(line)

    def _line(self, text: str | None = None, final: bool = False) -> None:
        now = time.monotonic()
        if text is None:
            elapsed = max(now - self.began, 1e-9)
            rate = self.computed / elapsed
            left = max(self.total - self.done, 0)
            if final:
                tail = f"done in {elapsed:.1f} s"
            else:
                tail = f"ETA {left / rate:.0f} s" if rate > 0 else "ETA ?"
            text = f"{self.done}/{self.total} {self.unit}s, {rate:.1f} {self.unit}s/s, {tail}"
        print(f"{self.desc}: {text}", file=sys.stderr, flush=True)
        self.last_line = now

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.mode == "plain":
            self._line(final=True)
