"""The command line: the only module that imports click.

Each command parses its options and calls one library function; errors from
the library (:class:`~robograde.errors.RobogradeError`) become one-line
messages with exit status 2, never tracebacks.
"""

from __future__ import annotations

import functools
import sys

import click

from . import __version__
from .errors import RobogradeError
from .grade import check_file
from .report import result_json, result_text, solution_json, solution_latex, solution_text, solution_yaml, template_yaml
from .solving import parse_values, solve
from .spec import ProblemSpec

__all__ = ["main", "cli"]


class InputError(click.ClickException):
    """Unusable input (a bad problem file, submission or option): exit status 2."""

    exit_code = 2


def reports_errors(command):
    """Turn RobogradeError into a one-line click error with the error's exit status."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except RobogradeError as exc:
            error = InputError(str(exc))
            error.exit_code = exc.exit_code
            raise error from None

    return wrapper


def _assignments(values: tuple[str, ...]) -> dict[str, str]:
    out = {}
    for item in values:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise click.BadParameter(f"expected NAME=VALUE, got {item!r}", param_hint="--at")
        out[name.strip()] = value.strip()
    return out


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="robograde")
def cli():
    """Grade and check robot-manipulator dynamics coursework (Craig's conventions)."""


@cli.command("solve")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--question", "-q", "questions", multiple=True, metavar="ID", help="Solve only this question (repeatable).")
@click.option(
    "--format", "-f", "fmt", type=click.Choice(["text", "latex", "json", "yaml"]), default="text", show_default=True
)
@click.option("--at", "at", multiple=True, metavar="NAME=VALUE", help="Substitute a value (repeatable).")
@click.option("--budget", type=float, default=5.0, show_default=True, help="Seconds of simplification per entry.")
@reports_errors
def solve_command(problem, questions, fmt, at, budget):
    """Print the answer key of PROBLEM (a problem YAML file)."""
    spec = ProblemSpec.from_file(problem)
    solution = solve(spec, list(questions) or None, parse_values(spec, _assignments(at)), budget=budget)
    render = {"text": solution_text, "latex": solution_latex, "json": solution_json, "yaml": solution_yaml}[fmt]
    click.echo(render(solution), nl=False)


@cli.command("check")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.argument("submission", type=click.Path(dir_okay=False))
@click.option("--format", "-f", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@click.option("--reveal/--no-reveal", default=False, show_default=True, help="Show the expected answers of wrong entries.")
@click.option("--color/--no-color", default=None, help="Colour the text report (default: when on a terminal).")
@reports_errors
def check_command(problem, submission, fmt, reveal, color):
    """Check SUBMISSION against PROBLEM. Exit 0 when all correct, 1 when not, 2 on unusable input."""
    spec = ProblemSpec.from_file(problem)
    result = check_file(spec, submission, reveal=reveal)
    if fmt == "json":
        click.echo(result_json(result), nl=False)
    else:
        use_color = sys.stdout.isatty() if color is None else color
        click.echo(result_text(result, color=use_color), nl=False)
    sys.exit(0 if result.all_correct else 1)


@cli.command("template")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--output", "-o", type=click.Path(dir_okay=False, writable=True), help="Write here instead of stdout.")
@reports_errors
def template_command(problem, output):
    """Write a blank submission for PROBLEM: the questions, their shapes and the symbols allowed."""
    text = template_yaml(ProblemSpec.from_file(problem))
    if output:
        with open(output, "w", encoding="utf-8") as handle:
            handle.write(text)
    else:
        click.echo(text, nl=False)


def main(argv=None):
    """Entry point of the ``robograde`` console script."""
    return cli.main(args=argv, prog_name="robograde")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
