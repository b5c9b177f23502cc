"""The config key reference, generated from the schema: docs/config.md.

    python -m drumsweep.config_reference > docs/config.md

:func:`config_reference` walks the pydantic models of :mod:`drumsweep.config` from
``Config`` down (their fields, annotations, defaults, constraints and descriptions; nested
models, unions such as ``Values = list[float] | Range``, mappings, ``Literal`` choices and
the ``kind`` of a discriminated union) and returns one Markdown table per model: dotted key,
type, default, description.  Nothing here names a field, so a field added to the schema
appears in the reference without a change here; tests/test_config_reference.py fails while
docs/config.md differs from what this returns.

Imports only :mod:`drumsweep.config` and pydantic: nothing is compiled.
"""
from __future__ import annotations

import inspect
import re
import sys
import types
import typing
from dataclasses import dataclass, field
from typing import Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from drumsweep import config

COMMAND = "python -m drumsweep.config_reference > docs/config.md"

HEADER = f"""# Config keys

Every key of a drumsweep config, generated from the field descriptions of the schema in
`drumsweep/config.py` by

```bash
{COMMAND}
```

Do not edit this page by hand: change the description in `drumsweep/config.py` and
regenerate it (`tests/test_config_reference.py` fails while it is stale).  Units are SI (m,
kg, s, N, rad, rad/s), as each description gives them; drum speeds Omega are angular
velocities in rad/s.  A config is a YAML mapping; a section refuses a key it does not list,
naming it, unless the section says otherwise.  `required` marks a key without a default,
`null` is YAML's null, and a dotted key `a.b.c` is written nested in YAML (`a: {{b: {{c: ...}}}}`).
"""

#: Constraint metadata of a field (annotated_types, as pydantic's ``Field(gt=...)`` stores it),
#: by class name -> (attribute, how it reads).
CONSTRAINTS = {
    "Gt": ("gt", "> {}"),
    "Ge": ("ge", "≥ {}"),
    "Lt": ("lt", "< {}"),
    "Le": ("le", "≤ {}"),
    "MinLen": ("min_length", "length ≥ {}"),
    "MaxLen": ("max_length", "length ≤ {}"),
}


@dataclass
class Place:
    """Where a model is reached: its dotted path and, below a discriminated union, the tag."""

    path: str
    context: str = ""

    def label(self) -> str:
        where = f"`{self.path}`" if self.path else "Top level"
        return where + (f" with `{self.context}`" if self.context else "")


@dataclass
class Section:
    model: type[BaseModel]
    places: list[Place] = field(default_factory=list)

    @property
    def anchor(self) -> str:
        return self.model.__name__.lower()

    @property
    def shared(self) -> bool:
        return len(self.places) > 1

    def heading(self) -> str:
        if self.shared:
            return f"`{{{', '.join(self.model.model_fields)}}}` ({self.model.__name__})"
        return f"{self.places[0].label()} ({self.model.__name__})"

    def key(self, name: str) -> str:
        if self.shared:
            return name
        path = self.places[0].path
        return f"{path}.{name}" if path else name


def sections(root: type[BaseModel] = config.Config) -> list[Section]:
    """Every model reachable from ``root``, in the order a depth-first walk of the fields meets
    them, each with every place it is reached at."""
    found: dict[type[BaseModel], Section] = {}

    def walk(model: type[BaseModel], place: Place) -> None:
        section = found.setdefault(model, Section(model))
        if place in section.places:
            return
        section.places.append(place)
        for name, info in model.model_fields.items():
            path = f"{place.path}.{name}" if place.path else name
            discriminator = _discriminator(info)
            for child, suffix in _models_in(info.annotation):
                context = place.context
                if discriminator is not None and discriminator in child.model_fields:
                    tags = get_args(_strip(child.model_fields[discriminator].annotation))
                    context = f"{discriminator}: {tags[0]}" if len(tags) == 1 else context
                walk(child, Place(path + suffix, context))

    walk(root, Place(""))
    return list(found.values())


def config_reference() -> str:
    """docs/config.md: the header, the contents and one table per model of the schema."""
    found = sections()
    lines = [HEADER, "## Contents", ""]
    lines += [f"- [{section.heading()}](#{section.anchor})" for section in found]
    for section in found:
        lines += ["", f'<a id="{section.anchor}"></a>', "", f"## {section.heading()}", ""]
        doc = section.model.__dict__.get("__doc__")
        if doc:
            lines += [_text(paragraph) + "\n" for paragraph in inspect.cleandoc(doc).split("\n\n")]
        if section.shared:
            lines += ["Given at " + ", ".join(place.label() for place in section.places) + ".", ""]
        if section.model.model_config.get("extra") == "allow":
            lines += ["Keys beyond those listed here are allowed (see above).", ""]
        lines += ["| key | type | default | description |", "|---|---|---|---|"]
        for name, info in section.model.model_fields.items():
            cells = (f"`{section.key(name)}`", _type_cell(info), _default(info), _cell(info.description or ""))
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- annotations
def _strip(annotation: Any) -> Any:
    """``Annotated[X, ...]`` -> ``X``."""
    while get_origin(annotation) is typing.Annotated:
        annotation = get_args(annotation)[0]
    return annotation


def _is_union(annotation: Any) -> bool:
    return get_origin(annotation) in (Union, types.UnionType)


def _is_model(annotation: Any) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, BaseModel)


def _discriminator(info: FieldInfo) -> str | None:
    """The tag field of a discriminated union, on the field or inside its ``Annotated``."""
    if isinstance(info.discriminator, str):
        return info.discriminator
    stack = [info.annotation]
    while stack:
        annotation = stack.pop()
        if get_origin(annotation) is typing.Annotated:
            for meta in get_args(annotation)[1:]:
                if isinstance(getattr(meta, "discriminator", None), str):
                    return meta.discriminator
        stack.extend(get_args(annotation))
    return None


def _models_in(annotation: Any) -> list[tuple[type[BaseModel], str]]:
    """The models an annotation holds, each with the key suffix that leads to it (a mapping's
    values: ``.<key>``, a list's items: ``[]``)."""
    annotation = _strip(annotation)
    if _is_model(annotation):
        return [(annotation, "")]
    origin, args = get_origin(annotation), get_args(annotation)
    if _is_union(annotation):
        return [found for arg in args for found in _models_in(arg)]
    if origin is dict and len(args) == 2:
        return [(model, ".<key>" + suffix) for model, suffix in _models_in(args[1])]
    if origin in (list, tuple, set, frozenset) and args:
        return [(model, "[]" + suffix) for arg in args if arg is not Ellipsis for model, suffix in _models_in(arg)]
    return []


def _type_text(annotation: Any) -> str:
    annotation = _strip(annotation)
    if annotation is type(None):
        return "`null`"
    if annotation is Any:
        return "any"
    if _is_model(annotation):
        return f"[{annotation.__name__}](#{annotation.__name__.lower()})"
    origin, args = get_origin(annotation), get_args(annotation)
    if _is_union(annotation):
        members = sorted(args, key=lambda arg: _strip(arg) is type(None))  # null last
        return " or ".join(_type_text(arg) for arg in members)
    if origin is Literal:
        return " or ".join(f"`{_plain(value)}`" for value in args)
    if origin is dict and len(args) == 2:
        return f"mapping of {_type_text(args[0])} to {_type_text(args[1])}"
    if origin in (list, tuple, set, frozenset):
        if not args or all(arg is Any for arg in args):
            return f"`{origin.__name__}`"
        if all(isinstance(arg, type) and not _is_model(arg) for arg in args):
            return f"`{origin.__name__}[{', '.join(arg.__name__ for arg in args)}]`"
        return f"{origin.__name__} of " + " or ".join(_type_text(arg) for arg in args if arg is not Ellipsis)
    return f"`{getattr(annotation, '__name__', str(annotation))}`"


def _type_cell(info: FieldInfo) -> str:
    text = _type_text(info.annotation)
    if len(get_args(_strip(info.annotation))) == 1 and get_origin(_strip(info.annotation)) is Literal:
        text = "the value " + text
    discriminator = _discriminator(info)
    if discriminator is not None:
        text += f", chosen by `{discriminator}`"
    limits = []
    for meta in info.metadata:
        rule = CONSTRAINTS.get(type(meta).__name__)
        if rule is not None:
            limits.append(rule[1].format(_number(getattr(meta, rule[0]))))
    return _cell(text + (f" ({', '.join(limits)})" if limits else ""))


# --------------------------------------------------------------------------- values
def _default(info: FieldInfo) -> str:
    if info.is_required():
        return "required"
    value = info.default_factory() if info.default_factory is not None else info.default
    if isinstance(value, BaseModel):
        name = type(value).__name__
        return f"[its defaults](#{name.lower()})"
    return _cell(f"`{_plain(value)}`")


def _plain(value: Any) -> str:
    """A value as YAML would give it: null, true / false, numbers without trailing zeros."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return _number(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_plain(item) for item in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{key}: {_plain(item)}" for key, item in value.items()) + "}"
    return str(value)


def _number(value: int | float) -> str:
    """1e4 -> 10000, 5.7e5 -> 5.7e5, 1e-09 -> 1e-9, 0.001 -> 0.001, 2500.0 -> 2500."""
    if isinstance(value, int):
        return str(value)
    text = repr(float(value))
    if "e" in text:
        mantissa, exponent = text.split("e")
        return f"{mantissa.removesuffix('.0')}e{int(exponent)}"
    text = text.removesuffix(".0")
    digits = text.lstrip("-")
    if "." not in digits and len(digits) > 5:  # a large round number: mantissa and exponent
        significant = digits.rstrip("0")
        mantissa = significant[0] + (f".{significant[1:]}" if len(significant) > 1 else "")
        return f"{text[:len(text) - len(digits)]}{mantissa}e{len(digits) - 1}"
    return text


def _text(text: str) -> str:
    """Docstring prose as Markdown: one line, ``code`` as `code`, a bare < escaped."""
    return _escape_tags(" ".join(text.split()).replace("``", "`"))


def _cell(text: str) -> str:
    """Table-cell text: one line, a bare < escaped, | escaped (in code spans too, as tables need)."""
    return _escape_tags(" ".join(text.split())).replace("|", "\\|")


def _escape_tags(text: str) -> str:
    """``<`` outside code spans as ``\\<``, so that ``runs/<id>.h5`` is not read as an HTML tag."""
    parts = text.split("`")
    for i in range(0, len(parts), 2):  # the even parts lie outside code spans
        parts[i] = re.sub(r"(?<!\\)<", r"\\<", parts[i])
    return "`".join(parts)


def main() -> None:
    sys.stdout.write(config_reference())


if __name__ == "__main__":
    main()
