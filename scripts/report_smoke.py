#!/usr/bin/env python
"""The smoke sweep's report page and its screenshot in docs: docs/figures/report_smoke.png.

    python scripts/report_smoke.py                   # sweep into a temporary folder
    python scripts/report_smoke.py --outdir out/smoke  # reuse (resume) that folder

Runs ``configs/smoke.yaml`` (``drumsweep run``, resumed if the folder holds it), writes
``report.html`` (``drumsweep report``), renders it in headless Chromium at 1200 x 2000 px
(``drumsweep.report.screenshot``) and prints the page's size, its embedded figures and the
screenshot's path (docs/usage.md shows the screenshot).
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from drumsweep import report

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", type=Path, default=None, help="sweep folder [default: a temporary one]")
    parser.add_argument("--png", type=Path, default=ROOT / "docs" / "figures" / "report_smoke.png")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="report-smoke-") as tmp:
        outdir = args.outdir or Path(tmp) / "smoke"
        subprocess.run([sys.executable, "-m", "drumsweep.cli", "run", str(ROOT / "configs" / "smoke.yaml"),
                        "-o", str(outdir), "--no-progress"], check=True)
        page = report.write_report(outdir)
        text = page.read_text()
        figures = len(re.findall(r'src="data:image/png;base64,', text))
        report.screenshot(page, args.png)
        print(f"{page}: {page.stat().st_size / 1e3:.0f} kB, {figures} embedded PNG figures, "
              f"{len(report.page_references(text))} references outside the page")
        print(f"screenshot: {args.png} (1200 x 2000 px)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
