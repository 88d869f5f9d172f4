"""Read YAML safely: a safe loader, with bounds on size, nodes, aliases and depth.

Problem and submission files are untrusted. PyYAML's safe loader already
refuses Python tags; on top of it this module bounds the file size, the
number of values the document expands to (a "billion laughs" file is refused
without being expanded), the alias uses and the nesting depth, and reports
every failure as a located error naming the file.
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
    max_depth: int = 64  # also bounds the C parser's own recursion
    max_documents: int = 100


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """The C (libyaml) safe loader when PyYAML has it (same results, ~10x faster), refusing duplicate keys.

    YAML lets a later key silently replace an earlier one; in a problem or a
    submission that hides a typo or a second answer, so it is an error here.
    """

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:  # an unhashable key: the base class reports it
                break
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}; each key may appear once", key_node.start_mark
                )
        return super().construct_mapping(node, deep=deep)


class _Refused(Exception):
    """Internal: a limit was hit."""


def _check_structure(document: Any, limits: YamlLimits) -> None:
    """Refuse documents whose *expanded* size or depth exceeds the limits, in time linear in the file.

    YAML aliases make a document a graph: a few hundred bytes can stand for
    billions of nodes ("billion laughs"). Sizes are computed once per shared
    node, so the check itself never expands anything.
    """
    sizes: dict[int, tuple[int, int]] = {}  # id(container) -> (expanded nodes, depth)
    aliases = 0
    stack: list[tuple[Any, bool]] = [(document, False)]
    seen: set[int] = set()
    while stack:
        node, children_done = stack.pop()
        if not isinstance(node, (list, dict)):
            continue
        key = id(node)
        children = list(node.values()) + list(node.keys()) if isinstance(node, dict) else node
        if not children_done:
            if key in seen:
                aliases += 1
                if aliases > limits.max_aliases:
                    raise _Refused(f"more than {limits.max_aliases} YAML aliases (*name); write the values out")
                continue
            seen.add(key)
            stack.append((node, True))
            stack.extend((child, False) for child in children)
            continue
        size, depth = 1, 1
        for child in children:
            if isinstance(child, (list, dict)):
                child_size, child_depth = sizes[id(child)]
                size += child_size
                depth = max(depth, child_depth + 1)
            else:
                size += 1
        if size > limits.max_nodes:
            raise _Refused(f"the YAML expands to more than {limits.max_nodes:,} values; the file is too large")
        if depth > limits.max_depth:
            raise _Refused(f"YAML nested more than {limits.max_depth} levels deep")
        sizes[key] = (size, depth)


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
    documents: list[Any] = []
    loader = None
    try:
        loader = _Loader(text)
        while loader.check_data():
            if len(documents) >= limits.max_documents:
                raise _Refused(f"more YAML documents than the limit of {limits.max_documents}")
            document = loader.get_data()
            _check_structure(document, limits)
            documents.append(document)
    except _Refused as exc:
        raise error.at(source, (), str(exc)) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        what = exc.problem or str(exc)
        if "tag" in str(exc) and "constructor" in str(exc):
            what = "YAML tags such as !!python/... are not allowed" if "python" in str(exc) else f"unknown YAML tag ({what})"
        raise error([Complaint(source, (), f"invalid YAML: {where}{what}")]) from None
    except yaml.YAMLError as exc:
        raise error.at(source, (), f"invalid YAML: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    except RecursionError:
        raise error.at(source, (), "YAML nested too deeply") from None
    finally:
        if loader is not None:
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
