#!/usr/bin/env python
"""Rewrite the generated parts of the docs that come from the code itself (not from runs):

    python scripts/regenerate_docs.py

docs/config.md (``drumsweep.config_reference``: every config key from the schema's field
descriptions) and the slot table of docs/architecture.md (``drumsweep.engine.slot_table``).
tests/test_config_reference.py and tests/test_architecture.py fail when either is stale.
"""
from __future__ import annotations

from pathlib import Path

from drumsweep.bench.markdown import generated_block, with_block
from drumsweep.config_reference import config_reference
from drumsweep.engine import slot_table

DOCS = Path(__file__).resolve().parents[1] / "docs"


def main() -> None:
    (DOCS / "config.md").write_text(config_reference())
    architecture = DOCS / "architecture.md"
    text = architecture.read_text()
    if generated_block(text, "slot table") is None:
        raise SystemExit(f"{architecture}: the slot table's markers are missing")
    architecture.write_text(with_block(text, "slot table", "drumsweep.engine.slot_table()", slot_table()))
    print(f"wrote {DOCS / 'config.md'} and the slot table of {architecture}")


if __name__ == "__main__":
    main()
