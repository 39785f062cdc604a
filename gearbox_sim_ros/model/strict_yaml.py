"""YAML input that cannot silently mean something else (no ROS, no numpy).

Every YAML file the package reads from a user (model configuration, sweep
cases, scenarios, the node's parameter file check) goes through
:func:`load_yaml`, which differs from ``yaml.safe_load`` in two ways:

* a mapping that gives the same key twice is an error (``safe_load`` keeps
  the last one without a word, so a typo'd override silently loses);
* ``2e11`` and ``1e-3`` are numbers, as in YAML 1.2 and JSON (PyYAML follows
  YAML 1.1, which needs a dot and a signed exponent, and reads them as
  strings). So a string is only ever a string: a quoted ``"1500"`` where a
  number belongs is rejected by the checks downstream, not converted.

Errors are a :class:`~gearbox_sim_ros.model.config.ConfigError` on one line,
with the line and column; with ``echo=False`` the message carries nothing
read from the file (for files a remote caller names, see the node).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml


class YamlInputError(ValueError):
    """The text is not valid YAML for us (syntax, duplicate key); one-line message."""


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader with duplicate-key detection and YAML 1.2 exponent floats."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[Any, yaml.Node] = {}
        for key_node, _value_node in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key: the base class reports it
                break
            if duplicate:
                mark = key_node.start_mark
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", mark)
            seen[key] = key_node
        return super().construct_mapping(node, deep=deep)


# 1e-3, 2e11, 2.5E+3, .5e2 (an exponent, with or without a dot or a sign)
_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", _EXPONENT_FLOAT, list("-+0123456789.")
)
_StrictLoader.add_constructor("tag:yaml.org,2002:map", _StrictLoader.construct_mapping)


def _describe(error: yaml.YAMLError, echo: bool) -> str:
    mark = getattr(error, "problem_mark", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    problem = getattr(error, "problem", None) or "invalid YAML"
    if not echo:
        # the problem text can quote the offending characters: say only where
        problem = "duplicate key" if problem.startswith("duplicate key") else "invalid YAML"
    problem = " ".join(str(problem).split())
    return f"{problem} at {where}" if where else problem


def parse_yaml(text: str, *, echo: bool = True) -> Any:
    """Parse YAML text strictly (see the module docstring).

    Raises :class:`YamlInputError` with a one-line message (line and column).
    """
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as error:
        raise YamlInputError(_describe(error, echo)) from None


def load_yaml(path: str | Path, what: str, *, echo: bool = True) -> Any:
    """Read and strictly parse a YAML file; ``what`` names it in errors.

    Raises :class:`YamlInputError`: ``<what> '<path>' cannot be read: <cause>``
    or ``<what> '<path>' is not valid YAML: <problem> at line L, column C``.
    """
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as error:
        cause = getattr(error, "strerror", None) or (
            "not a text file" if isinstance(error, UnicodeDecodeError) else str(error)
        )
        raise YamlInputError(f"{what} {str(path)!r} cannot be read: {cause}") from None
    try:
        return parse_yaml(text, echo=echo)
    except YamlInputError as error:
        raise YamlInputError(f"{what} {str(path)!r} is not valid YAML: {error}") from None
