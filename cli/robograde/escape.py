"""Student-controlled text made safe for the format it lands in.

Student ids (from file and folder names and ``student:`` keys), file names, answer
texts echoed back and error messages quoting the input are all written into
reports. Every such string goes through one of these functions at the point it is
written, for the format it is written in:

- :func:`printable`: the terminal and plain text. Control characters (C0 but, in
  multi-line text, newline and tab; DEL; C1), lone surrogates, U+FFFE/U+FFFF, the
  bidirectional-override characters and the Unicode line separators are shown
  escaped (``\\x1b``, ``\\n``, ``\\u202e``; a byte of a file name that is not UTF-8 as
  ``\\xff``, as :func:`robograde.roster.shown` shows it), so nothing a student writes can move the
  cursor, retitle a terminal or reorder a line.
- :func:`markdown`, :func:`code_span`, :func:`code_block`: Markdown (feedback and
  summary files, the problem sheet). A character is backslash-escaped where CommonMark or
  GitHub's Markdown would read it as markup (``<`` and ``[`` always, ``_`` unless inside a word,
  ``#`` or ``-`` only at the start of a line...), nowhere else, so an id such as ``craig-6.7``
  reads as it is written; code spans and fenced blocks use a fence longer than any run of
  backticks inside them.
- :func:`html_text`: HTML pages (text content and quoted attribute values): control
  characters shown escaped as for the terminal, then ``& < > " '`` as character references
  (:func:`html.escape`), so nothing a student writes opens a tag, closes an attribute or
  reorders a line.
- :func:`xml_text`: JUnit XML (ElementTree escapes ``& < > "``; this removes what
  XML 1.0 forbids outright, which would make the whole file unparseable).
- :func:`csv_cell`: a text cell of ``grades.csv``, neutralised against formula
  injection as OWASP advises.
- :func:`json_text`: JSON written with ``ensure_ascii=False``: lone surrogates
  (undecodable bytes in a file name) written as ``\\udcxx`` escapes, the same
  string to every JSON reader; nothing else changes.

Escaping is idempotent on its own output for :func:`printable` (it never escapes
a backslash), so text escaped once, stored, and escaped again is unchanged.
"""

from __future__ import annotations

import html
import re

__all__ = ["printable", "markdown", "code_span", "code_block", "html_text", "xml_text", "csv_cell", "json_text"]

_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}

#: Characters never written as they are: C0 and C1 controls, DEL, surrogates, U+FFFE/U+FFFF,
#: the bidirectional embedding/override/isolate controls, and the line/paragraph separators.
_UNSAFE = re.compile("[\x00-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff\u202a-\u202e\u2066-\u2069\u2028\u2029]")
_UNSAFE_MULTILINE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff\u202a-\u202e\u2066-\u2069\u2028\u2029]")


def _escape_char(match: re.Match) -> str:
    ch = match.group()
    if ch in _NAMED:
        return _NAMED[ch]
    code = ord(ch)
    if 0xDC80 <= code <= 0xDCFF:  # a byte that is not UTF-8, as os.fsdecode keeps it (surrogateescape)
        return f"\\x{code - 0xDC00:02x}"
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def printable(text, *, multiline: bool = False) -> str:
    """``text`` with every control or format character shown escaped (``\\x1b``, ``\\n``).

    ``multiline`` keeps newlines and tabs (for a report of several lines); otherwise the
    result is one line.
    """
    return (_UNSAFE_MULTILINE if multiline else _UNSAFE).sub(_escape_char, str(text))


#: Characters with a meaning wherever they stand in a line: code spans (`), emphasis (*, which
#: works inside a word too), links and images ([ ]), raw HTML and autolinks (<), GFM table cells (|)
#: and strikethrough (~, inside a word too), and math ($, as GitHub renders it).
_ANYWHERE = frozenset("`*[]<|~$")
#: ASCII punctuation: what a backslash escapes in CommonMark (a backslash before anything else is a backslash).
_PUNCTUATION = frozenset("!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~")
#: What makes a line a block other than a paragraph when it starts it (after up to 3 spaces;
#: "the end" counts as a space, as our own markup may follow): an ATX heading (1 to 6 ``#`` and a
#: space), a block quote (``>``), a list item (``-`` or ``+`` and a space, digits and ``.`` or ``)``
#: and a space), a thematic break or setext underline (a line of ``-`` or of ``=``). ``*`` and
#: ``_`` are escaped anywhere already. The group ``m`` is the character to escape.
_LINE_START = re.compile(r" {0,3}(?:(?P<m>#)#{0,5}(?= |$)|(?P<m2>[-+])(?= |$)|\d{1,9}(?P<m3>[.)])(?= |$)"
                         r"|(?P<m4>>)|(?P<m5>-)[- ]*$|(?P<m6>=)[= ]*$)")
#: A heading's closing sequence: a run of ``#`` after a space at the end of the line.
_CLOSING = re.compile(r"(?:^| )(#+) *$")
#: GFM extended autolinks that a backslash can break: www. and SCHEME://.
_AUTOLINK = re.compile(r"(?<![A-Za-z0-9])www(?=\.)|[A-Za-z][A-Za-z0-9+.-]*(?=://)", re.IGNORECASE)


def markdown(text, *, line_start: bool = True) -> str:
    """Plain text for a Markdown line, shown as it is: one line (:func:`printable`), a backslash
    before each character that CommonMark or GitHub's Markdown would read as markup where it stands,
    and only there, so that ``craig-6.7`` stays ``craig-6.7``.

    Escaped everywhere: `` ` * [ ] < | ~ $`` (code, emphasis, links and images, HTML, tables,
    strikethrough, math). Escaped where they mean something: ``_`` unless inside a word (between
    letters or digits, where it is never emphasis: ``s_01``), ``\\`` before punctuation or at the
    end (where it would escape what follows), ``&`` before a letter or ``#`` or at the end (an
    entity), ``!`` at the end (an image, should a ``[`` follow), the ``.`` of ``www.`` and the ``:``
    of ``http://`` (autolinks), a closing run of ``#`` after a space (a heading's closing
    sequence), and, when ``line_start`` (the text may begin a line, a list item or a table cell:
    the default), what would open another block there: ``# x``, ``>``, ``- x``, ``+ x``, ``1. x``,
    ``1) x``, ``---``, ``===`` (:data:`_LINE_START`). An e-mail address is still linked by GitHub's
    autolink extension (no escape stops it); its link shows exactly the text written.
    """
    body = printable(text)
    marks = set()  # indices of the characters to escape
    n = len(body)
    for i, ch in enumerate(body):
        nxt = body[i + 1] if i + 1 < n else ""
        if ch in _ANYWHERE:
            marks.add(i)
        elif ch == "\\":
            if not nxt or nxt in _PUNCTUATION:
                marks.add(i)
        elif ch == "&":
            if not nxt or nxt == "#" or (nxt.isascii() and nxt.isalpha()):
                marks.add(i)
        elif ch == "!":
            if not nxt:
                marks.add(i)
        elif ch == "_":
            j = i
            while j < n and body[j] == "_":
                j += 1
            k = i
            while k > 0 and body[k - 1] == "_":
                k -= 1
            if not (k > 0 and body[k - 1].isalnum() and j < n and body[j].isalnum()):
                marks.add(i)
    for m in _AUTOLINK.finditer(body):
        marks.add(m.end())  # the "." of www. or the ":" of ://
    start = _LINE_START.match(body) if line_start else None
    if start:
        marks.add(next(start.start(g) for g in ("m", "m2", "m3", "m4", "m5", "m6") if start.group(g)))
    closing = _CLOSING.search(body)
    if closing:
        marks.add(closing.start(1))
    return "".join("\\" + ch if i in marks else ch for i, ch in enumerate(body))


def _longest_backtick_run(text: str) -> int:
    return max((len(run) for run in re.findall(r"`+", text)), default=0)


def code_span(text) -> str:
    """Text as an inline code span (shown literally): one line, fenced by more backticks than
    any run inside it."""
    body = printable(text)
    fence = "`" * (_longest_backtick_run(body) + 1)
    if body.startswith("`") or body.endswith("`") or (body.startswith(" ") and body.endswith(" ") and body.strip()):
        body = f" {body} "  # CommonMark strips one space from each end
    return f"{fence}{body}{fence}"


def code_block(text) -> list[str]:
    """The lines of a fenced code block showing ``text`` literally: its control characters
    escaped, its fence longer than any run of backticks inside it (at least three)."""
    body = printable(text, multiline=True).rstrip("\n")
    fence = "`" * max(3, _longest_backtick_run(body) + 1)
    return [fence, body, fence]


def html_text(text, *, multiline: bool = False) -> str:
    """Text for HTML, in an element or a quoted attribute value: control and format characters
    shown escaped (:func:`printable`; ``multiline`` keeps newlines and tabs, for a ``<pre>``), then
    ``& < > " '`` written as character references."""
    return html.escape(printable(text, multiline=multiline), quote=True)


def xml_text(text, *, multiline: bool = True) -> str:
    """Text for an XML element or attribute: what XML 1.0 forbids (and what a terminal showing
    the CI log would obey) escaped; ElementTree escapes the markup characters itself."""
    return printable(text, multiline=multiline)


#: What makes a spreadsheet read a cell as a formula (OWASP, "CSV Injection"; ASVS 1.2.10).
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r", "\n", "\x00")


def csv_cell(text) -> str:
    """A text cell of a CSV file: control characters escaped, and a cell a spreadsheet would
    take for a formula (one starting, after any spaces, with ``= + - @``, tab, CR or NUL)
    prefixed with ``'``, which spreadsheets take as "this is text". Numbers are not text
    cells: never pass one here."""
    cell = printable(text)
    if cell.lstrip(" ").startswith(_FORMULA_START):
        cell = "'" + cell
    return cell


_SURROGATE = re.compile("[\ud800-\udfff]")


def json_text(dumped: str) -> str:
    """JSON text from ``json.dumps(..., ensure_ascii=False)`` made writable as UTF-8: a lone
    surrogate (it can only stand inside a string) becomes its ``\\uXXXX`` escape, which every
    JSON reader reads back as the same string. Anything else is unchanged."""
    return _SURROGATE.sub(lambda m: f"\\u{ord(m.group()):04x}", dumped)
