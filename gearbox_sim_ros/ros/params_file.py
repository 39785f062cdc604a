"""Check the ``--params-file`` arguments of a node before rcl reads them.

rcl reports a missing or malformed parameter file as a multi-line error from
its C parser, and, like any YAML 1.1 reader, keeps the last of two equal keys
without a word. This reads each file first with the strict loader
(:mod:`gearbox_sim_ros.model.strict_yaml`) and says what is wrong in one line.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..model.config import ConfigError
from ..model.strict_yaml import YamlInputError, load_yaml


def check_params_files(argv: Sequence[str]) -> None:
    """Raise :class:`ConfigError` for the first unreadable or malformed parameter file."""
    args = list(argv)
    for i, arg in enumerate(args):
        if arg != "--params-file":
            continue
        if i + 1 >= len(args) or args[i + 1].startswith("-"):
            raise ConfigError("--params-file needs a file name")
        path = args[i + 1]
        try:
            data = load_yaml(path, "--params-file")
        except YamlInputError as error:
            raise ConfigError(str(error)) from None
        ok = isinstance(data, Mapping) and all(
            isinstance(v, Mapping) and isinstance(v.get("ros__parameters", {}), Mapping)
            for v in data.values()
        )
        if not ok:
            raise ConfigError(
                f"--params-file {path!r} is not a ROS parameter file: expected "
                "'<node name>: {ros__parameters: {name: value, ...}}'"
            )
