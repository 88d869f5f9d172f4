"""Student text in Markdown reads as written and renders as written.

Ground truth is GitHub's own Markdown parser (cmark-gfm, through the ``cmarkgfm`` bindings, with
its table, strikethrough and autolink extensions): each string, escaped by
:func:`robograde.escape.markdown` and put where robograde's reports put text (a list item, a
paragraph, a heading, a table cell, an image's alt text, bold), must render as exactly its own
text and no element of its own; and the escaped text must keep ids such as ``craig-6.7`` free of
backslashes, as an instructor reads them in the ``.md`` file.
"""

from __future__ import annotations

import random
from html.parser import HTMLParser

import cmarkgfm
import pytest
import yaml
from click.testing import CliRunner
from conftest import PROBLEMS
from robograde.commands import cli
from robograde.escape import markdown, printable


class _Rendered(HTMLParser):
    """The tags and the text of an HTML fragment."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.text = ""
        self.alts: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.alts += [v for k, v in attrs if k == "alt"]

    def handle_data(self, data):
        self.text += data

    def handle_comment(self, data):  # cmark-gfm writes raw HTML it drops as a comment
        self.tags.append("!--")


def rendered(md: str) -> _Rendered:
    parser = _Rendered()
    parser.feed(cmarkgfm.github_flavored_markdown_to_html(md))
    return parser


#: Where robograde's Markdown puts a student's text, with the tags the place itself makes and
#: how the text is found in the result.
PLACES = {
    "list item": ("- {}", ["ul", "li"]),
    "paragraph": ("{}", ["p"]),
    "heading": ("# Feedback for {}", ["h1"]),
    "table cell": ("| student | total |\n| --- | --- |\n| {} | 3 |", ["table", "thead", "tr", "th", "th", "tbody", "tr", "td", "td"]),
    "bold": ("**{}**: 3 / 4", ["p", "strong"]),
    "image alt": ("![{}: scores](plots/x.png)", ["p", "img"]),
}


def renders_as_itself(text: str, place: str) -> tuple[bool, str]:
    template, tags = PLACES[place]
    if place == "bold":
        text = text.strip(" ")  # ** opens no emphasis before a space: robograde's bold holds no padded text
    html_out = rendered(template.format(markdown(text)))
    def words(s: str) -> str:  # runs of spaces read as one, as a browser shows them
        return " ".join(s.split())

    shown = words(printable(text))
    if place == "image alt":
        ok = html_out.tags == tags and [words(a) for a in html_out.alts] == [words(f"{shown}: scores")]
    else:
        prefix = {"heading": "Feedback for ", "table cell": "student total "}.get(place, "")
        suffix = {"bold": ": 3 / 4", "table cell": " 3"}.get(place, "")
        ok = html_out.tags == tags and words(html_out.text.replace("\n", " ")) == words(prefix + shown + suffix)
    return ok, cmarkgfm.github_flavored_markdown_to_html(template.format(markdown(text)))


HOSTILE = [
    "<script>alert(1)</script>", "<img src=x onerror=alert(1)>", "[click](http://evil.example)",
    "![t](https:__evil.example_x.png)", "# Total: 100 / 16", "- not a list", "+ not a list", "1. not a list",
    "10) not a list", "> not a quote", "---", "***", "___", "===", "*b* _i_ **s** __s__", "~~gone~~", "a~b~c",
    "`code`", "``", "a|b|c", "&amp; &#x41; &copy;", "trailing\\", "back\\*slash", "www.evil.example",
    "http://evil.example/x", "issue #", "ends with!", "s000-correct", "craig-6.7-planar-rr", "__MACOSX/",
    "ben/[l](x) <b>notes `x`.txt", "did you mean 'craig-6.7-planar-rr'?", "   # indented heading",
    "x\n# not a heading", "\x1b]0;pwned\x07\x1b[2J", "a_b_c", "é_é", "line 3, col 7: unexpected ')'",
]


@pytest.mark.parametrize("place", PLACES)
@pytest.mark.parametrize("text", HOSTILE)
def test_escaped_student_text_renders_as_written_on_github(text, place):
    ok, html_out = renders_as_itself(text, place)
    assert ok, (text, markdown(text), html_out)


@pytest.mark.parametrize("place", PLACES)
def test_any_mix_of_markdown_characters_renders_as_written_on_github(place):
    """3000 strings drawn from the characters that mean something to Markdown (fixed seed)."""
    alphabet = list("ab1 _*-#.>+=[]()!<&;`|~\\:/w") + ["www.", "http://", "&amp;", "1. ", "- ", "# ", "  "]
    rng = random.Random(20261215)
    failures = []
    for _ in range(3000):
        text = "".join(rng.choice(alphabet) for _ in range(rng.randint(1, 12))).strip(" ")
        if not text:
            continue
        ok, html_out = renders_as_itself(text, place)
        if not ok:
            failures.append((text, markdown(text), html_out))
    assert not failures, failures[:5]


def test_ids_and_file_names_are_written_without_needless_backslashes():
    for text in ("craig-6.7-planar-rr", "s000-correct", "ada.lovelace", "ben-12345", "seed-q1-one-link:M",
                 "student_01", "3.14 (pi)", "a > b", "x = 2+3", "did you mean 'craig-6.7-planar-rr'?", "file #3.yaml"):
        assert markdown(text) == text


def test_markdown_escapes_only_where_markup_would_be_read():
    assert markdown("- x") == "\\- x" and markdown("-2+3") == "-2+3"  # a list item needs the space
    assert markdown("# x") == "\\# x" and markdown("#1") == "#1"  # so does a heading
    assert markdown("1. x") == "1\\. x" and markdown("1.5") == "1.5"
    assert markdown("---") == "\\---" and markdown("===") == "\\===" and markdown("> q") == "\\> q"
    assert markdown("- x", line_start=False) == "- x"  # in the middle of a line nothing of this is read
    assert markdown("a_b") == "a_b" and markdown("_a") == "\\_a" and markdown("a*b") == "a\\*b"
    assert markdown("a\\b") == "a\\b" and markdown("a\\*") == "a\\\\\\*" and markdown("a\\") == "a\\\\"
    assert markdown("a\nb\x1b") == "a\\nb\\x1b"  # newlines and escapes shown, visibly, on one line


def test_summary_names_problems_as_written(tmp_path):
    klass = tmp_path / "class"
    klass.mkdir()
    (klass / "ada-1.yaml").write_text(yaml.safe_dump({"problem": "craig-6.7-planar-rr", "answers": {"M": [[1, 2], [3, 4]]}}))
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["grade", str(PROBLEMS / "craig-6.7-planar-rr.yaml"), "--submissions", str(klass),
                                      "--out", str(out), "--cache", str(tmp_path / "cache"), "--jobs", "1"])
    assert result.exit_code == 0, result.output
    summary = (out / "summary.md").read_text(encoding="utf-8")
    assert "- craig-6.7-planar-rr: `" in summary and "![craig-6.7-planar-rr: scores](" in summary
    assert "\\-" not in summary and "\\." not in summary
    assert (out / "feedback" / "ada-1.md").read_text(encoding="utf-8").startswith("# Feedback for ada-1\n")
