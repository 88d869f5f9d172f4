"""Read YAML safely: a safe loader, with bounds on size, nodes, aliases and depth.

Problem and submission files are untrusted. PyYAML's safe loader already
refuses Python tags; on top of it this module bounds the file size, the
number of nodes, the number of alias uses (a "billion laughs" file is
refused instead of expanded) and the nesting depth, and reports every
failure as a located error naming the file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Type

import yaml

from .errors import Complaint, _LocatedError

__all__ = ["YamlLimits", "load_yaml", "load_yaml_documents", "read_text"]


@dataclass(frozen=True)
class YamlLimits:
    """Bounds applied while reading one YAML file."""

    max_bytes: int = 2_000_000
    max_nodes: int = 200_000
    max_aliases: int = 100
    max_depth: int = 64
    max_documents: int = 100


class _BoundedLoader(yaml.SafeLoader):
    """A safe loader that counts nodes and alias uses while composing."""

    def __init__(self, stream: str, limits: YamlLimits):
        super().__init__(stream)
        self._limits = limits
        self._nodes = 0
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent, index):  # noqa: D401 (PyYAML hook)
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > self._limits.max_aliases:
                raise _Refused(f"more than {self._limits.max_aliases} YAML aliases (*name); write the values out")
        self._nodes += 1
        if self._nodes > self._limits.max_nodes:
            raise _Refused(f"more than {self._limits.max_nodes} YAML nodes; the file is too large")
        self._depth += 1
        try:
            if self._depth > self._limits.max_depth:
                raise _Refused(f"YAML nested more than {self._limits.max_depth} levels deep")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _Refused(Exception):
    """Internal: a limit was hit while composing."""


def read_text(path: str | os.PathLike, *, error: Type[_LocatedError], max_bytes: int) -> str:
    """Read a UTF-8 text file of at most ``max_bytes`` bytes, or raise ``error``."""
    source = os.fspath(path)
    try:
        size = os.path.getsize(source)
        if size > max_bytes:
            raise error.at(source, (), f"file is {size:,} bytes; the limit is {max_bytes:,}")
        with open(source, "rb") as handle:
            raw = handle.read(max_bytes + 1)
    except OSError as exc:
        raise error.at(source, (), f"cannot read the file: {exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error.at(source, (), f"not UTF-8 text (byte {exc.start})") from None


def _load(text: str, source: str | None, error: Type[_LocatedError], limits: YamlLimits) -> list[Any]:
    if len(text.encode("utf-8", "surrogatepass")) > limits.max_bytes:
        raise error.at(source, (), f"text is larger than {limits.max_bytes:,} bytes")
    loader = _BoundedLoader(text, limits)
    documents: list[Any] = []
    try:
        while loader.check_data():
            if len(documents) >= limits.max_documents:
                raise _Refused(f"more than {limits.max_documents} YAML documents")
            documents.append(loader.get_data())
    except _Refused as exc:
        raise error.at(source, (), str(exc)) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        what = exc.problem or str(exc)
        if "python/" in str(exc) or "constructor for the tag" in str(exc):
            what = "YAML tags such as !!python/... are not allowed"
        raise error([Complaint(source, (), f"invalid YAML: {where}{what}")]) from None
    except yaml.YAMLError as exc:
        raise error.at(source, (), f"invalid YAML: {exc}") from None
    except RecursionError:
        raise error.at(source, (), "YAML nested too deeply") from None
    finally:
        loader.dispose()
    return documents


def load_yaml(text: str, *, source: str | None, error: Type[_LocatedError], limits: YamlLimits = YamlLimits()) -> Any:
    """Parse one YAML document from ``text``; an empty text is an error."""
    documents = _load(text, source, error, limits)
    if len(documents) != 1:
        found = "no YAML document" if not documents else f"{len(documents)} YAML documents"
        raise error.at(source, (), f"expected one YAML document, found {found}")
    return documents[0]


def load_yaml_documents(
    text: str, *, source: str | None, error: Type[_LocatedError], limits: YamlLimits = YamlLimits()
) -> list[Any]:
    """Parse every YAML document in ``text`` (``---`` separated), skipping empty ones."""
    return [doc for doc in _load(text, source, error, limits) if doc is not None]
