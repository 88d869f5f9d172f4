"""Read YAML safely: a safe loader, with bounds on size, nodes, aliases and depth.

Problem and submission files are untrusted. PyYAML's safe loader already
refuses Python tags; on top of it this module bounds the file size, the
number of values the document expands to (a "billion laughs" file is refused
without being expanded), the alias uses and the nesting depth, and reports
every failure as a located error naming the file.

The messages for the usual slips say what to do: a tab used for indentation
names its line and column, an unclosed ``[`` or ``{`` names the line where
it opens, and a file that is not UTF-8 names the offending byte and its
offset. A document's top-level mapping is a :class:`Document`, which keeps
the text of its plain scalars as written (:func:`as_written`: a student id
``0012345`` is not the octal number 5349).
"""

from __future__ import annotations

import errno
import os
import re
from dataclasses import dataclass
from typing import Any, Mapping, Type

import yaml

from .errors import RobogradeError, _LocatedError

__all__ = ["DateText", "Document", "YamlLimits", "as_written", "load_yaml", "load_yaml_documents", "read_text", "top_level_keys"]


@dataclass(frozen=True)
class YamlLimits:
    """Bounds applied while reading one YAML file."""

    max_bytes: int = 2_000_000
    max_nodes: int = 200_000
    max_aliases: int = 100
    max_depth: int = 64  # also bounds the C parser's own recursion
    max_documents: int = 100
    max_int_chars: int = 100  # an integer's digits, checked before int() is called


class Document(dict):
    """A document's top-level mapping: a dict that also keeps its plain scalars' text as written.

    ``written`` maps each key whose value is a plain (unquoted) scalar to
    that scalar's source text. YAML 1.1 reads ``0012345`` as the octal
    number 5349, ``1.10`` as 1.1 and ``12:30`` as 750; the text is what
    the author wrote.
    """

    written: Mapping[str, str]

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.written = {}


#: An integer as a person writes it: YAML's other integer forms (hexadecimal, octal, binary,
#: base 60, with underscores) are kept as the text written (``_Checked.construct_bounded_int``).
_DECIMAL_INT = re.compile(r"[-+]?(?:0|[1-9][0-9]*)")
_DECIMAL_FLOAT = re.compile(r"[-+]?(?:[0-9]+\.[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)")


class DateText(str):
    """A plain scalar YAML 1.1 reads as a date or a time (``2024-02-30``, ``2024-01-01 12:00``): kept as the text written.

    It is text wherever text is expected (notes, titles, ids). Where a number
    or a formula is expected it is refused (by :mod:`robograde.safeexpr`):
    ``2024-01-01`` there is far more likely a slip than the subtraction 2024 - 1 - 1.
    """


def as_written(data: Any, key: str) -> Any:
    """``data[key]`` (None when absent), as the text written when it was a plain scalar YAML read as non-text.

    A value YAML resolved to a number, a boolean or a date comes back as its
    source text (``student: 0012345`` gives '0012345'); text, null, lists
    and mappings, and data that did not come from this module, are returned
    unchanged.
    """
    if not isinstance(data, dict):
        return None
    value = data.get(key)
    if value is None or isinstance(value, (str, list, dict)):
        return value
    written = getattr(data, "written", {})
    return written.get(key, value)


_TAG = "tag:yaml.org,2002:"
#: The tags a file may write explicitly (``!!int "12"``); any other explicit tag is refused.
_ALLOWED_TAGS = frozenset(_TAG + t for t in ("str", "int", "float", "bool", "null", "seq", "map"))
#: Tags YAML gives plain scalars by itself: a date (``2024-02-30``) or ``=``, read as text.
_TEXT_TAGS = frozenset(_TAG + t for t in ("timestamp", "value"))


def _short_tag(tag: str) -> str:
    return "!!" + tag[len(_TAG):] if tag.startswith(_TAG) else tag


class _NodeError(yaml.YAMLError):
    """Internal: a value that cannot be built, at its node (located by :func:`_node_path`)."""

    def __init__(self, node, message: str):
        super().__init__(message)
        self.node = node
        self.message = message


class _Checked:
    """What robograde adds to PyYAML's safe loader.

    - Duplicate keys are refused: YAML lets a later key silently replace an
      earlier one; in a problem or a submission that hides a typo or a
      second answer.
    - Top-level mappings are Documents.
    - Dates and times are text: ``notes: 2024-02-30`` is the text the author
      wrote, not a date (nor an error). Explicit tags other than the
      standard ``!!str !!int !!float !!bool !!null !!seq !!map`` are refused.
    - An integer of more than ``max_int_chars`` characters is refused before
      Python converts it (``int()`` refuses 4,300 digits with a ValueError).
    - A value a tag cannot build (``!!int "abc"``) is an error at its node,
      never a Python exception.
    """

    _document_node = None
    _max_int_chars = YamlLimits.max_int_chars

    def construct_document(self, node):
        self._document_node = node
        return super().construct_document(node)

    def construct_object(self, node, deep=False):
        if node in self.constructed_objects:
            return self.constructed_objects[node]
        tag = node.tag
        if tag not in _ALLOWED_TAGS and not (tag in _TEXT_TAGS and self._implicit(node)):
            if "python" in tag:
                raise _NodeError(node, "YAML tags such as !!python/... are not allowed")
            if tag == _TAG + "merge":
                raise _NodeError(node, "YAML merge keys (<<) are not allowed; write the keys out")
            raise _NodeError(
                node, f"the YAML tag {_short_tag(tag)} is not allowed (allowed: !!str, !!int, !!float, "
                "!!bool, !!null, !!seq, !!map); write the value without a tag",
            )
        try:
            return super().construct_object(node, deep=deep)
        except (ValueError, ArithmeticError, LookupError, TypeError):
            value = node.value if isinstance(node, yaml.ScalarNode) else None
            shown = f"{value[:40]!r}{'...' if len(value) > 40 else ''}" if isinstance(value, str) else "this value"
            raise _NodeError(node, f"{shown} is not a valid {_short_tag(tag)}; remove the tag or correct the value") from None

    def _implicit(self, node) -> bool:
        """Whether a plain scalar has its tag from YAML itself (``2024-02-30``), not from an explicit tag."""
        return (
            isinstance(node, yaml.ScalarNode) and not node.style
            and self.resolve(yaml.ScalarNode, node.value, (True, False)) == node.tag
        )

    def construct_as_text(self, node):
        text = self.construct_scalar(node)
        return DateText(text) if node.tag == _TAG + "timestamp" else text

    def construct_bounded_int(self, node):
        text = self.construct_scalar(node)
        if self._implicit(node) and not _DECIMAL_INT.fullmatch(text):
            # YAML 1.1 reads 0x1F as 31, 0755 as 493 (octal), 1_000 as 1000 and 12:30 as 750 (base 60):
            # nobody writing an answer or a problem means those, so the text is kept as written, and
            # read (or refused, with its own message) as text is where a number or a formula goes
            return text
        digits = text.lstrip("+-").replace("_", "")
        if len(digits) > self._max_int_chars:
            raise _NodeError(
                node, f"an integer of {len(digits):,} digits; at most {self._max_int_chars} are allowed "
                "(quote it to write text)",
            )
        return self.construct_yaml_int(node)

    def construct_decimal_float(self, node):
        """A float as a person writes it (1.5, -2.5e-3; .inf and .nan, which are refused where a number
        goes, as not finite); YAML 1.1's other float forms (1:30.5 in base 60, 1_000.5) are kept as the
        text written, as for integers."""
        if self._implicit(node) and not _DECIMAL_FLOAT.fullmatch(self.construct_scalar(node)):
            return self.construct_scalar(node)
        return self.construct_yaml_float(node)

    def construct_document_map(self, node):
        """The mapping constructor: a Document for the top-level node, a dict elsewhere."""
        top = node is self._document_node
        data = Document() if top else {}
        yield data
        data.update(self.construct_mapping(node))
        if top:
            data.written = {
                key.value: value.value
                for key, value in node.value
                if isinstance(key, yaml.ScalarNode) and key.tag == "tag:yaml.org,2002:str"
                and isinstance(value, yaml.ScalarNode) and not value.style  # plain: None (Python) or '' (libyaml)
            }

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


class _PureLoader(_Checked, yaml.SafeLoader):
    """The pure-Python safe loader with robograde's checks."""


class _Loader(_Checked, getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """The loader used: the C (libyaml) safe loader when PyYAML has it (same results, ~10x faster)."""


for _cls in (_PureLoader, _Loader):
    _cls.add_constructor(_TAG + "map", _Checked.construct_document_map)
    _cls.add_constructor(_TAG + "int", _Checked.construct_bounded_int)
    _cls.add_constructor(_TAG + "float", _Checked.construct_decimal_float)
    for _tag in _TEXT_TAGS:
        _cls.add_constructor(_tag, _Checked.construct_as_text)


def _node_path(root, target) -> tuple:
    """The YAML path (keys and indices) from ``root`` to the node ``target``; () when not found."""
    stack: list[tuple[Any, tuple]] = [(root, ())]
    seen: set[int] = set()
    while stack:
        node, path = stack.pop()
        if node is target:
            return path
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.SequenceNode):
            stack.extend((child, path + (k,)) for k, child in enumerate(node.value))
        elif isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                name = key.value if isinstance(key, yaml.ScalarNode) else "?"
                stack.append((key, path + (name,)))
                stack.append((value, path + (name,)))
    return ()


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


def _open_without_links(path: str, flags: int) -> int:
    """Open an absolute ``path`` walking it from ``/`` one component at a time, following no
    symbolic link anywhere in it (each folder opened with O_NOFOLLOW relative to the one before)."""
    parts = [p for p in path.split(os.sep) if p]
    nofollow = getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(os.sep, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        for part in parts[:-1]:
            try:
                nxt = os.open(part, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | nofollow, dir_fd=fd)
            except OSError as exc:
                if exc.errno in (errno.ELOOP, errno.ENOTDIR):
                    raise OSError(errno.ELOOP, f"a symbolic link in its path ({part!r}), not followed") from None
                raise
            os.close(fd)
            fd = nxt
        try:
            return os.open(parts[-1], flags | nofollow, dir_fd=fd)
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                raise OSError(errno.ELOOP, "a symbolic link, not followed") from None
            raise
    finally:
        os.close(fd)


def read_text(path: str | os.PathLike, *, error: Type[_LocatedError], max_bytes: int, no_links: bool = False) -> str:
    """Read a UTF-8 text file of at most ``max_bytes`` bytes, or raise ``error``.

    Only a regular file is read. The file is opened without blocking (a FIFO with no writer
    cannot hang the reader) and checked on the open descriptor (``fstat``: what is checked is
    what is read): a FIFO, socket or device (``/dev/zero``) is refused unread, and never more
    than ``max_bytes + 1`` bytes are read, even from a file that grows meanwhile. With
    ``no_links`` (an absolute path), no component of the path may be a symbolic link: the file
    is opened by walking the path without following links, so a folder swapped for a link while
    a class is graded cannot lead the reader elsewhere.
    """
    import stat as _stat

    source = os.fspath(path)
    try:
        flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)
        use_walk = no_links and os.path.isabs(source) and hasattr(os, "O_NOFOLLOW") and os.open in os.supports_dir_fd
        fd = _open_without_links(source, flags) if use_walk else os.open(source, flags)
        with os.fdopen(fd, "rb") as handle:
            info = os.fstat(handle.fileno())
            if _stat.S_ISDIR(info.st_mode):
                raise IsADirectoryError(21, "Is a directory")
            if not _stat.S_ISREG(info.st_mode):
                raise error.at(source, (), "cannot read the file: not a regular file (a FIFO, socket or device); give the file itself")
            if info.st_size > max_bytes:
                raise error.at(source, (), f"file is {info.st_size:,} bytes; the limit is {max_bytes:,}")
            raw = handle.read(max_bytes + 1)
    except OSError as exc:
        raise error.at(source, (), f"cannot read the file: {exc.strerror or exc}") from None
    if len(raw) > max_bytes:
        raise error.at(source, (), f"file is more than {max_bytes:,} bytes (it grew while read); the limit is {max_bytes:,}")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error.at(source, (), _not_utf8(raw, exc.start)) from None


def _not_utf8(raw: bytes, offset: int) -> str:
    byte = raw[offset]
    line = raw.count(b"\n", 0, offset) + 1
    hint = " (0xB0 is Latin-1's degree sign: write angles as 90deg)" if byte == 0xB0 else ""
    return f"not UTF-8 (byte 0x{byte:02X} at offset {offset}) on line {line}; save the file as UTF-8{hint}"


def _load(text: str, source: str | None, error: Type[_LocatedError], limits: YamlLimits) -> list[Any]:
    if len(text.encode("utf-8", "surrogatepass")) > limits.max_bytes:
        raise error.at(source, (), f"text is larger than {limits.max_bytes:,} bytes")
    documents: list[Any] = []
    loader = None
    try:
        loader = _Loader(text)
        loader._max_int_chars = limits.max_int_chars
        while loader.check_data():
            if len(documents) >= limits.max_documents:
                raise _Refused(f"more YAML documents than the limit of {limits.max_documents}")
            document = loader.get_data()
            _check_structure(document, limits)
            documents.append(document)
    except _Refused as exc:
        raise error.at(source, (), str(exc)) from None
    except _NodeError as exc:
        mark = exc.node.start_mark
        path = _node_path(loader._document_node, exc.node)
        raise error.at(source, path, f"invalid YAML: line {mark.line + 1}, column {mark.column + 1}: {exc.message}") from None
    except yaml.MarkedYAMLError as exc:
        raise error.at(source, (), f"invalid YAML: {_describe(exc, text)}") from None
    except yaml.YAMLError as exc:
        raise error.at(source, (), f"invalid YAML: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    except RecursionError:
        raise error.at(source, (), "YAML nested too deeply") from None
    finally:
        if loader is not None:
            loader.dispose()
    return documents


_CLOSERS = {"[": "]", "{": "}"}


def _describe(exc: yaml.MarkedYAMLError, text: str) -> str:
    """The message for a YAML syntax error, the same for the C and the pure-Python loader."""
    mark = exc.problem_mark
    what = exc.problem or str(exc)
    if "tag" in str(exc) and "constructor" in str(exc):
        what = "YAML tags such as !!python/... are not allowed" if "python" in str(exc) else f"unknown YAML tag ({what})"
    if mark is None:
        return what
    where = f"line {mark.line + 1}, column {mark.column + 1}"
    if _char_at(text, mark) == "\t":
        return f"a tab character at {where}; use spaces (YAML does not allow tabs for indentation)"
    opened = exc.context_mark
    opener = _char_at(text, opened) if opened is not None else None
    if opener in _CLOSERS and exc.context and "flow" in exc.context:
        closer = _CLOSERS[opener]
        if not _closed(text, opened.index):
            return f"{where}: the {opener!r} opened at line {opened.line + 1} is never closed (expected ',' or {closer!r} here)"
        return f"{where}: {what} (inside the {opener!r} opened at line {opened.line + 1}, column {opened.column + 1})"
    if opener in ("'", '"') and exc.context and "quoted" in exc.context and "end of stream" in what:
        return f"{where}: the {opener} opened at line {opened.line + 1}, column {opened.column + 1} is never closed"
    return f"{where}: {what}"


def _char_at(text: str, mark: Any) -> str | None:
    """The character a YAML mark points at (marks count characters in both loaders)."""
    index = getattr(mark, "index", None)
    if isinstance(index, int) and 0 <= index < len(text):
        return text[index]
    return None


def _closed(text: str, start: int) -> bool:
    """Whether the flow collection opening at ``text[start]`` has its closing bracket later in the text.

    A scan good enough for an error message: brackets nest, quoted scalars
    and comments are skipped, and a bracket of the other kind where this one
    should close (``[a, b}``) leaves it unclosed.
    """
    stack: list[str] = []
    k = start
    n = len(text)
    while k < n:
        c = text[k]
        if c in _CLOSERS:
            stack.append(_CLOSERS[c])
        elif c in "]}":
            if c != stack.pop():
                return False
            if not stack:
                return True
        elif c in "'\"" and (k == 0 or text[k - 1] in " \t\n\r[{,:"):
            k = _skip_quoted(text, k)
        elif c == "#" and (k == 0 or text[k - 1] in " \t\n\r"):
            while k < n and text[k] not in "\r\n":
                k += 1
        k += 1
    return False


def _skip_quoted(text: str, start: int) -> int:
    """The index of the quote closing the scalar quoted at ``text[start]`` (or the end of the text)."""
    quote = text[start]
    k = start + 1
    while k < len(text):
        if quote == '"' and text[k] == "\\":
            k += 2
            continue
        if text[k] == quote:
            if quote == "'" and text[k + 1 : k + 2] == "'":
                k += 2
                continue
            return k
        k += 1
    return len(text)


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


class _SniffError(_LocatedError):
    """Internal: a file read only to guess its kind."""


def top_level_keys(path: str | os.PathLike, *, limits: YamlLimits = YamlLimits()) -> frozenset[str] | None:
    """The text keys of a YAML file's top-level mappings (every document), or None when it cannot be read as YAML.

    For guessing what kind of file a user passed (a problem or a submission);
    it never raises.
    """
    try:
        text = read_text(path, error=_SniffError, max_bytes=limits.max_bytes)
        documents = _load(text, os.fspath(path), _SniffError, limits)
    except RobogradeError:
        return None
    keys = {k for doc in documents if isinstance(doc, dict) for k in doc if isinstance(k, str)}
    return frozenset(keys)
