"""The README's commands work as shown, the README stays a front door, and the links of the
hand-written pages resolve.

Every line of a fenced shell block in README.md is a command this file runs: the two install
commands by their target (the main job into a temporary folder; the test command as
``--collect-only``), and every ``drumsweep <subcommand>`` as ``drumsweep <subcommand> --help``.
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
MAX_LINES = 200
#: The README's two commands: install and run the main job, install and run the tests.
MAIN_JOB = "python -m pip install . && drumsweep run configs/smoke.yaml -o out/smoke --plot"
TEST_COMMAND = 'python -m pip install ".[test]" && python -m pytest -q'
#: The pages whose relative links and anchors must resolve.
PAGES = ["README.md", "CONTRIBUTING.md", "CHANGELOG.md",
         *sorted(f"docs/{page.name}" for page in (ROOT / "docs").glob("*.md"))]

FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)
SHELL = {"bash", "sh", "shell", "console"}


def shell_lines(text: str) -> list[str]:
    """The commands of the fenced shell blocks: one per line, comments and blank lines dropped."""
    lines = []
    for language, body in FENCE.findall(text):
        if language in SHELL:
            for line in body.splitlines():
                command = line.split(" #")[0].strip()
                if command and not command.startswith("#"):
                    lines.append(command)
    return lines


def subcommands(lines: list[str]) -> set[str]:
    return {shlex.split(line)[1] for line in lines if line.startswith("drumsweep ") and len(shlex.split(line)) > 1}


def cli(*args: str, cwd: Path = ROOT, timeout: float = 600) -> subprocess.CompletedProcess:
    """``drumsweep ARGS`` from this checkout (``python -m drumsweep.cli``)."""
    return subprocess.run([sys.executable, "-m", "drumsweep.cli", *args], cwd=cwd, env=_env(), capture_output=True,
                          text=True, timeout=timeout)


def _env() -> dict[str, str]:
    """This checkout first on the path, so that the subprocess imports the code under test."""
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}


README_LINES = shell_lines(README.read_text())


def test_readme_is_a_front_door():
    lines = README.read_text().splitlines()
    assert len(lines) <= MAX_LINES, f"README.md has {len(lines)} lines; at most {MAX_LINES} (move detail to docs/)"


def test_readme_shows_the_two_commands_and_nothing_this_file_does_not_run():
    assert MAIN_JOB in README_LINES and TEST_COMMAND in README_LINES
    unknown = [line for line in README_LINES if line not in (MAIN_JOB, TEST_COMMAND)
               and not line.startswith("drumsweep ")]
    assert not unknown, f"README.md shows commands tests/test_readme.py does not run: {unknown}"


def test_readme_shows_every_command():
    from drumsweep.cli import main

    missing = sorted(set(main.commands) - subcommands(README_LINES))
    assert not missing, f"README.md's shell blocks do not show: {', '.join(f'drumsweep {c}' for c in missing)}"


@pytest.mark.parametrize("subcommand", sorted(subcommands(README_LINES)))
def test_readme_subcommand_has_help(subcommand):
    done = cli(subcommand, "--help", timeout=120)
    assert done.returncode == 0, done.stderr
    assert "Example" in done.stdout


def test_readme_main_job(tmp_path):
    argv = shlex.split(MAIN_JOB.split("&&")[1])
    assert argv[:2] == ["drumsweep", "run"] and "-o" in argv
    argv[argv.index("-o") + 1] = str(tmp_path / "smoke")
    done = cli(*argv[1:])
    assert done.returncode == 0, done.stderr
    out = tmp_path / "smoke"
    assert (out / "results.csv").is_file() and (out / "summary.csv").is_file()
    assert sorted((out / "figures").glob("*.png")), "--plot drew no figure"


def test_readme_test_command_collects():
    argv = shlex.split(TEST_COMMAND.split("&&")[1])
    assert argv == ["python", "-m", "pytest", "-q"]
    done = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q"], cwd=ROOT, env=_env(),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]


# --------------------------------------------------------------------------- links
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation but - and _ dropped, spaces as -."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(text: str) -> set[str]:
    text = FENCE.sub("", text)
    found: set[str] = set(re.findall(r'<a (?:id|name)="([^"]+)"', text))
    seen: dict[str, int] = {}
    for heading in re.findall(r"^#{1,6} (.+)$", text, re.MULTILINE):
        base = slug(heading)
        found.add(base if base not in seen else f"{base}-{seen[base]}")
        seen[base] = seen.get(base, 0) + 1
    return found


@pytest.mark.parametrize("page", PAGES)
def test_links_resolve(page):
    path = ROOT / page
    if not path.is_file():
        pytest.fail(f"{page} is missing")
    text = path.read_text()
    broken = []
    for target in LINK.findall(re.sub(r"`[^`\n]*`", "", FENCE.sub("", text))):
        if re.match(r"[a-z]+:", target):  # https:, mailto:
            continue
        file, _, anchor = target.partition("#")
        linked = (path.parent / file).resolve() if file else path
        if not linked.exists():
            broken.append(target)
        elif anchor and linked.suffix == ".md" and anchor not in anchors(linked.read_text()):
            broken.append(target)
    assert not broken, f"{page}: links that lead nowhere: {broken}"
