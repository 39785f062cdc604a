"""Where the node may read and write files (no rclpy: plain path logic).

Anyone on the ROS domain can set the node's parameters and call its
services, so the paths they name (``record_directory``, ``scenario_file``,
``~/start_recording``, ``~/load_scenario``) are confined to the directories
given at start-up in the read-only parameter ``allowed_directories``
(default: the node's working directory and ``~/.ros/gearbox_sim``).

A path is allowed when, with ``~`` expanded, relative paths taken from the
node's working directory at start-up, every symlink followed and every
``..`` applied, it is one of those directories or lies below one. So
``bags/../../etc`` and a symlink ``bags -> /etc`` are both rejected. What
does not exist yet is resolved lexically (it cannot be a symlink yet); a
symlink planted between the check and the use is not caught (the node does
not hold the directories open).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from ..model.config import ConfigError

#: the parameter's default, resolved at start-up
DEFAULT_ALLOWED_DIRECTORIES = (".", "~/.ros/gearbox_sim")


class PathNotAllowed(ConfigError):
    """A path a caller named resolves outside the allowed directories."""


class AllowedDirectories:
    """The resolved roots, and the checks for the paths callers name."""

    def __init__(self, entries: Sequence[str], cwd: str | Path | None = None) -> None:
        self.cwd = Path(cwd or os.getcwd()).resolve()
        roots: list[Path] = []
        for entry in entries:
            if not str(entry).strip():
                raise ConfigError("allowed_directories: an entry is empty")
            roots.append(self._resolve(str(entry)))
        self.roots = tuple(dict.fromkeys(roots))

    def _resolve(self, path: str) -> Path:
        p = Path(path).expanduser()
        if not p.is_absolute():
            p = self.cwd / p
        # realpath follows every symlink that exists and applies '..' to what is left
        return Path(os.path.realpath(p))

    def _describe(self) -> str:
        return ", ".join(str(r) for r in self.roots) or "none"

    def check(self, name: str, path: str) -> Path:
        """The resolved ``path`` if it lies inside an allowed directory.

        Raises :class:`PathNotAllowed` naming the parameter (or service field),
        the path as given and the allowed directories.
        """
        resolved = self._resolve(path)
        for root in self.roots:
            if resolved == root or root in resolved.parents:
                return resolved
        shown = f"{path!r}" if str(resolved) == path else f"{path!r} (resolves to {resolved})"
        raise PathNotAllowed(
            f"{name} = {shown} is outside the allowed directories: {self._describe()} "
            "(read-only parameter allowed_directories)"
        )

    def readable_file(self, name: str, path: str) -> Path:
        """:meth:`check`, and the path must be an existing regular file."""
        resolved = self.check(name, path)
        if not resolved.is_file():
            raise ConfigError(f"{name} = {path!r} is not a readable file")
        return resolved
