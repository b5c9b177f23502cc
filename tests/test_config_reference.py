"""docs/config.md is the generated key reference of the schema, and the schema describes every key.

Nothing here compiles a kernel: the generator imports only drumsweep.config and pydantic.
"""
from __future__ import annotations

import inspect
import os
import subprocess
import sys
from pathlib import Path
from typing import Literal

import pytest
from pydantic import BaseModel, Field

from drumsweep import config
from drumsweep.config_reference import COMMAND, config_reference, sections

pytestmark = pytest.mark.unit

ROOT = Path(__file__).resolve().parents[1]


def schema_models() -> list[type[BaseModel]]:
    """Every pydantic model defined in drumsweep/config.py."""
    return [obj for obj in vars(config).values()
            if inspect.isclass(obj) and issubclass(obj, BaseModel) and obj.__module__ == config.__name__]


def test_docs_config_md_is_the_generated_reference():
    page = ROOT / "docs" / "config.md"
    assert page.is_file(), f"docs/config.md is missing: run `{COMMAND}` in the repository"
    assert config_reference() == page.read_text(), (
        f"docs/config.md is stale (the schema in drumsweep/config.py changed): run `{COMMAND}` "
        "in the repository and commit the result")


def test_every_field_of_every_model_has_a_description():
    missing = [f"{model.__name__}.{name}" for model in schema_models()
               for name, info in model.model_fields.items() if not (info.description or "").strip()]
    assert not missing, f"fields without a description (Field(..., description=...)): {', '.join(missing)}"


def test_every_model_with_fields_is_in_the_reference():
    documented = {section.model for section in sections()}
    absent = [model.__name__ for model in schema_models() if model.model_fields and model not in documented]
    assert not absent, f"models the reference does not reach from Config: {', '.join(absent)}"


def test_a_new_field_appears_without_a_change_to_the_generator():
    class Inner(BaseModel):
        depth: float = Field(0.5, gt=0, description="how deep [m]")

    class Up(BaseModel):
        kind: Literal["up"] = Field(description="the tag")
        inner: Inner = Field(Inner(), description="an inner block")

    class Down(BaseModel):
        kind: Literal["down"] = Field(description="the tag")

    class Root(BaseModel):
        mode: Literal["a", "b"] = Field("a", description="a choice")
        values: list[float] | Inner = Field([1.0], description="a list or a block")
        ramp: Up | Down | None = Field(None, discriminator="kind", description="a tagged block")
        table: dict[str, Inner] = Field({}, description="blocks by name")

    found = {section.model: section for section in sections(Root)}
    assert list(found) == [Root, Inner, Up, Down]
    assert [(place.path, place.context) for place in found[Inner].places] == [
        ("values", ""), ("ramp.inner", "kind: up"), ("table.<key>", "")]
    assert found[Inner].key("depth") == "depth"  # a model given at several places: its own keys
    assert found[Up].key("inner") == "ramp.inner"
    assert found[Down].heading() == "`ramp` with `kind: down` (Down)"


def test_the_module_imports_no_kernels():
    code = ("import sys, drumsweep.config_reference; "
            "print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] in ('drumsweep', 'numba'))))")
    modules = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                             env=_env()).stdout.split()
    assert modules == ["drumsweep", "drumsweep.config", "drumsweep.config_reference"]


def test_main_prints_the_reference():
    out = subprocess.run([sys.executable, "-m", "drumsweep.config_reference"], capture_output=True, text=True,
                         check=True, cwd=ROOT, env=_env()).stdout
    assert out == config_reference()


def _env() -> dict[str, str]:
    """This checkout first on the path, so that the subprocess imports the code under test."""
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
