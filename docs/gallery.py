"""Render the answer keys of bundled problems in each output format, for docs/keys.md.

    make gallery        (or: .venv/bin/python docs/gallery.py)

For every format of ``robograde solve`` that a person reads (text, LaTeX, HTML, YAML) this
writes one screenshot (``docs/img/key-<format>.png``) and one PDF page
(``docs/img/key-<format>.pdf``): LaTeX through ``pdflatex`` (its first page rendered by
``pdftoppm``), the other three through headless Chromium (a page's screenshot and its
print to PDF; text and YAML are shown as the terminal shows them, in a monospace font).
Needs pdflatex, pdftoppm and chromium (Debian: texlive-latex-base texlive-latex-recommended
texlive-latex-extra poppler-utils chromium).
"""

from __future__ import annotations

import html
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"
PROBLEM = ROOT / "problems" / "craig-6.7-planar-rr.yaml"
LATEX_PROBLEM = ROOT / "problems" / "puma560-arm3.yaml"
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                  "--disable-component-update", "--no-first-run", "--disable-sync", "--hide-scrollbars")

TERMINAL = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 0; background: #1e1e1e; }}
pre {{ margin: 0; padding: 16px 20px; color: #e6e6e6; font: 14px/1.25 "DejaVu Sans Mono", monospace; }}
.prompt {{ color: #8fd18f; }}
</style></head>
<body><pre><span class="prompt">$ {command}</span>
{body}</pre></body></html>
"""


def need(tool: str) -> str:
    path = shutil.which(tool)
    if not path:
        sys.exit(f"gallery: {tool} is not on PATH (see this script's docstring for the packages)")
    return path


def robograde(*args: str) -> str:
    done = subprocess.run([sys.executable, "-m", "robograde", *args], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"gallery: robograde {' '.join(args)} failed:\n{done.stderr}")
    return done.stdout


def chromium(page: Path, png: Path, pdf: Path, width: int = 1000, height: int = 1300) -> None:
    browser = need("chromium")
    with tempfile.TemporaryDirectory() as profile:
        common = [browser, *CHROMIUM_FLAGS, f"--user-data-dir={profile}"]
        subprocess.run([*common, f"--window-size={width},{height}", f"--screenshot={png}", page.as_uri()],
                       check=True, capture_output=True)
        subprocess.run([*common, "--no-pdf-header-footer", f"--print-to-pdf={pdf}", page.as_uri()],
                       check=True, capture_output=True)


def terminal(fmt: str, work: Path) -> None:
    rel = PROBLEM.relative_to(ROOT)
    args = ["solve", str(rel)] + ([] if fmt == "text" else ["--format", fmt])
    page = work / f"key-{fmt}.html"
    page.write_text(TERMINAL.format(title=f"robograde solve ({fmt})", command=html.escape("robograde " + " ".join(args)),
                                    body=html.escape(robograde(*args))), encoding="utf-8")
    chromium(page, IMG / f"key-{fmt}.png", IMG / f"key-{fmt}.pdf")


def html_key(work: Path) -> None:
    page = work / "key.html"
    page.write_text(robograde("solve", str(PROBLEM.relative_to(ROOT)), "--format", "html"), encoding="utf-8")
    chromium(page, IMG / "key-html.png", IMG / "key-html.pdf")


def latex_key(work: Path) -> None:
    tex = work / "key.tex"
    tex.write_text(robograde("solve", str(LATEX_PROBLEM.relative_to(ROOT)), "--format", "latex"), encoding="utf-8")
    for _ in range(2):
        subprocess.run([need("pdflatex"), "-interaction=nonstopmode", "-halt-on-error", tex.name],
                       cwd=work, check=True, capture_output=True)
    subprocess.run([need("pdfseparate"), "-f", "1", "-l", "1", str(work / "key.pdf"), str(IMG / "key-latex.pdf")], check=True)
    subprocess.run([need("pdftoppm"), "-png", "-r", "90", "-f", "1", "-l", "1", "-singlefile", str(work / "key.pdf"),
                    str(IMG / "key-latex")], check=True)


def main() -> None:
    IMG.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for fmt in ("text", "yaml"):
            terminal(fmt, work)
        html_key(work)
        latex_key(work)
    for fmt in ("text", "latex", "html", "yaml"):
        print(f"wrote docs/img/key-{fmt}.png and docs/img/key-{fmt}.pdf")


if __name__ == "__main__":
    main()
