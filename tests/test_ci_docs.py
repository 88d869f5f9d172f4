"""The CI recipes of docs/ci.md and docs/ci/*.yml, run as written against a class built here.

The workflow files are read with yaml.safe_load and run by a small emulator of GitHub Actions
and GitLab CI: jobs in the order their ``needs`` give, a GitHub ``strategy.matrix`` as one job per
value (``${{ matrix.* }}`` and ``${{ strategy.job-total }}`` substituted), a GitLab ``parallel: N``
as N jobs with ``CI_NODE_INDEX``/``CI_NODE_TOTAL``, each job in a fresh workspace on a fresh
"machine" (its own home, cache and signing key), artifacts uploaded and downloaded as the
platforms do (upload-artifact's least-common-ancestor root, hidden files left out; GitLab's
paths, hidden files too, restored in the jobs that need them). Shell lines run in bash with the platform's
variables (``GITHUB_REPOSITORY``, ``GITHUB_ENV``, ``CI_PROJECT_PATH``...); every ``robograde``
command line is expanded by bash (quotes, ``$VAR``, ``${VAR#prefix}``, globs) and run in-process
with click's CliRunner. ``pip install`` lines are checked for a pinned package and not run; the
student repositories the grade-of-record recipe collects are local git repositories standing
in for GitHub's and GitLab's servers (``github.server_url`` / ``CI_SERVER_URL``).

Expected scores come from the problem files' points (a course reference solution earns all
of its problem's points, a problem not handed in none), never from robograde's outputs.
"""

from __future__ import annotations

import configparser
import csv
import fnmatch
import importlib.metadata
import io
import os
import re
import secrets
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from conftest import PROBLEMS, ROOT, SOLUTIONS
from robograde import __version__
from robograde.commands import cli

DOC = ROOT / "docs" / "ci.md"
CI = ROOT / "docs" / "ci"
SELF_CHECK = {"github": CI / "self-check.github.yml", "gitlab": CI / "self-check.gitlab-ci.yml"}
GRADE_OF_RECORD = {"github": CI / "grade-of-record.github.yml", "gitlab": CI / "grade-of-record.gitlab-ci.yml"}
CONSTRAINTS = CI / "robograde-constraints.txt"
INSTALL = 'python -m pip install --constraint "$ROBOGRADE_CONSTRAINTS" "$ROBOGRADE_WHEEL"'
#: The assignment's problems (course names -> bundled problems standing in for them).
QUESTIONS = {"hw4-q1": "seed-q1-one-link", "hw4-q2": "seed-q2-pr"}
GITLAB_KEYWORDS = {"stages", "default", "variables", "workflow", "include", "image", "services", "before_script", "after_script", "cache"}
BASH = shutil.which("bash")

MISSING_TOOLS = [tool for tool in ("bash", "git", "tar", "base64") if shutil.which(tool) is None]


@pytest.fixture(autouse=True)
def _tools():
    """The recipes run bash, git, tar and base64: under CI=true a missing one fails, elsewhere it skips."""
    if MISSING_TOOLS:
        message = f"the CI recipes need {', '.join(MISSING_TOOLS)}"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)


needs_packs = pytest.mark.skipif("seal" not in cli.commands, reason="robograde seal is not available yet (issue 10, part 2)")


def points(name: str) -> float:
    """A problem's maximum, read from its file."""
    return sum(q["points"] for q in yaml.safe_load((PROBLEMS / f"{name}.yaml").read_text())["questions"])


def load(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def github_jobs(workflow: dict) -> dict:
    return workflow["jobs"]


def gitlab_jobs(pipeline: dict) -> dict:
    return {k: v for k, v in pipeline.items() if k not in GITLAB_KEYWORDS and not k.startswith(".")}


def script_lines(path: Path) -> list[str]:
    """Every line of every shell script in a workflow file (GitHub run:, GitLab script items)."""
    data = load(path)
    texts = []
    if "jobs" in data:
        texts = [s.get("run", "") for job in data["jobs"].values() for s in job["steps"]]
    else:
        for job in gitlab_jobs(data).values():
            texts += job.get("before_script", []) + job.get("script", [])
    return [line.strip() for t in texts for line in t.splitlines() if line.strip()]


def robograde_lines(path: Path) -> list[str]:
    return [line for line in script_lines(path) if line.startswith("robograde ")]


# --------------------------------------------------------------------------- the emulator


@dataclass
class Invocation:
    job: str
    argv: list[str]
    exit_code: int
    output: str


@dataclass
class Runner:
    """One CI "platform" run: the jobs' logs, robograde invocations and artifacts."""

    root: Path
    secrets: dict = field(default_factory=dict)
    platform_env: dict = field(default_factory=dict)
    invocations: list = field(default_factory=list)
    artifacts: dict = field(default_factory=dict)
    logs: dict = field(default_factory=dict)
    installs: list = field(default_factory=list)

    def machine(self, job: str) -> dict:
        """A fresh runner machine for ``job``: its own home, temp folder, cache and no robograde on PATH
        but a stub that fails (a robograde call the emulator did not run in-process is an error)."""
        home = self.root / "machines" / re.sub(r"[^\w.-]", "_", job)
        for d in ("home", "tmp", "bin"):
            (home / d).mkdir(parents=True, exist_ok=True)
        stub = home / "bin" / "robograde"
        stub.write_text("#!/bin/sh\necho 'robograde run inside a shell construct the emulator cannot follow' >&2\nexit 127\n")
        stub.chmod(0o755)
        return {"PATH": f"{home / 'bin'}:{os.environ['PATH']}", "HOME": str(home / "home"), "TMPDIR": str(home / "tmp"),
                "LANG": "C.UTF-8", "CI": "true", "XDG_CACHE_HOME": str(home / "home" / ".cache"),
                "XDG_CONFIG_HOME": str(home / "home" / ".config"), **self.platform_env}

    def run_lines(self, job: str, text: str, env: dict, workspace: Path) -> tuple[int, dict]:
        """Run one script: robograde lines in-process, other lines (or the whole text when it holds no
        robograde line: loops and conditionals) in bash, variables carried from line to line."""
        chunks = text.splitlines() if any(line.strip().startswith("robograde ") for line in text.splitlines()) else [text]
        for chunk in chunks:
            line = chunk.strip()
            if not line:
                continue
            if re.match(r"(python -m )?pip install ", line):
                words = self.expand(line.split(" install ", 1)[1], env, workspace)
                if "--constraint" in words:  # the pinned versions must be in the job's checkout
                    constraints = workspace / words[words.index("--constraint") + 1]
                    assert constraints.is_file(), f"{job}: pip's constraints file {constraints.name} is not in the checkout"
                    assert constraints.read_text() == CONSTRAINTS.read_text()
                self.installs.append(words)
                continue
            code, env = self.robograde(job, line, env, workspace) if line.startswith("robograde ") else self.bash(job, chunk, env, workspace)
            if code != 0:
                return code, env
        return 0, env

    def expand(self, words: str, env: dict, workspace: Path) -> list[str]:
        """The words of a command line after bash's expansions (run with the job's variables)."""
        assert not re.search(r"[|;&<>`]", words), f"a robograde line must be one plain command: {words}"
        p = subprocess.run([BASH, "-c", 'printf "%s\\0" ' + words], env=env, cwd=workspace, capture_output=True, text=True, check=False)
        assert p.returncode == 0, p.stderr
        return p.stdout.split("\0")[:-1]

    def robograde(self, job: str, line: str, env: dict, workspace: Path) -> tuple[int, dict]:
        argv = self.expand(line[len("robograde "):], env, workspace)
        names = ("ROBOGRADE_SECRET", "ROBOGRADE_CACHE_KEY_FILE", "XDG_CACHE_HOME", "XDG_CONFIG_HOME", "CI", "HOME")
        overrides = {n: env.get(n) for n in names}
        if not overrides["ROBOGRADE_CACHE_KEY_FILE"]:  # the machine's own key: ~/.config/robograde/cache-key
            overrides["ROBOGRADE_CACHE_KEY_FILE"] = str(Path(env["XDG_CONFIG_HOME"]) / "robograde" / "cache-key")
        cwd = os.getcwd()
        os.chdir(workspace)
        try:
            result = CliRunner().invoke(cli, argv, env=overrides)
        finally:
            os.chdir(cwd)
        assert result.exception is None or isinstance(result.exception, SystemExit), (argv, result.output)
        self.invocations.append(Invocation(job, argv, result.exit_code, result.output))
        self.logs[job] = self.logs.get(job, "") + f"$ robograde {' '.join(argv)}\n{result.output}"
        return result.exit_code, env

    def bash(self, job: str, chunk: str, env: dict, workspace: Path) -> tuple[int, dict]:
        dump = workspace.parent / f".env-{os.getpid()}"
        script = f"set -a\n{chunk}\nenv -0 > '{dump}'\n"
        p = subprocess.run([BASH, "-eo", "pipefail", "-c", script], env=env, cwd=workspace, capture_output=True, text=True, check=False)
        self.logs[job] = self.logs.get(job, "") + f"$ {chunk}\n{p.stdout}{p.stderr}"
        if p.returncode != 0:
            return p.returncode, env
        pairs = [item.partition("=") for item in dump.read_text().split("\0") if "=" in item]
        dump.unlink()
        return 0, {k: v for k, _, v in pairs if k not in ("_", "SHLVL", "PWD", "OLDPWD")}


# ---- GitHub Actions


_EXPRESSION = re.compile(r"\$\{\{\s*([^}]+?)\s*\}\}")


def substitute(value, context: dict):
    """``${{ name }}`` replaced in every string of ``value`` (only the names in ``context``)."""
    if isinstance(value, str):
        def one(m):
            assert m.group(1) in context, f"the emulator does not know the expression {m.group(0)}"
            return str(context[m.group(1)])
        return _EXPRESSION.sub(one, value)
    if isinstance(value, list):
        return [substitute(v, context) for v in value]
    if isinstance(value, dict):
        return {k: substitute(v, context) for k, v in value.items()}
    return value


def order(jobs: dict) -> list[str]:
    """Job names in an order their ``needs`` allow (each need exists, no cycle)."""
    done: list[str] = []

    def visit(name, seen=()):
        assert name in jobs, f"needs names no job {name!r}"
        assert name not in seen, f"jobs need each other: {seen}"
        needs = jobs[name].get("needs", [])
        for n in [needs] if isinstance(needs, str) else needs:
            visit(n, (*seen, name))
        if name not in done:
            done.append(name)

    for name in jobs:
        visit(name)
    return done


def hidden(path: Path, root: Path) -> bool:
    return any(part.startswith(".") for part in path.relative_to(root).parts)


def copy_visible(src: Path, dst: Path, *, hidden_too: bool = False) -> None:
    """``src`` (a file or folder) into ``dst``, hidden files left out (upload-artifact@v4's default)
    unless ``hidden_too`` (GitLab's artifacts keep them)."""
    if src.is_file():
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)
        return
    for f in src.rglob("*"):
        if f.is_file() and (hidden_too or not hidden(f, src)):
            (dst / f.relative_to(src)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dst / f.relative_to(src))


def run_github(runner: Runner, path: Path, repository: Path, *, github: dict) -> dict:
    """Run a GitHub Actions workflow; returns each job instance's outcome (True: succeeded)."""
    workflow = load(path)
    assert workflow.get("on", workflow.get(True)), "a workflow needs triggers (on:)"
    outcomes = {}
    for name in order(workflow["jobs"]):
        job = workflow["jobs"][name]
        matrix = job.get("strategy", {}).get("matrix", {})
        assert len(matrix) <= 1, "the emulator runs a one-variable matrix"
        values = [{}] if not matrix else [{next(iter(matrix)): v} for v in next(iter(matrix.values()))]
        for index, combo in enumerate(values):
            context = {f"matrix.{k}": v for k, v in combo.items()}
            context.update({"strategy.job-total": len(values), "strategy.job-index": index,
                            **{f"secrets.{k}": v for k, v in runner.secrets.items()},
                            **{f"github.{k}": v for k, v in github.items()}})
            instance = f"{name} ({', '.join(map(str, combo.values()))})" if combo else name
            outcomes[instance] = run_github_job(runner, instance, substitute(job, context),
                                                substitute(workflow.get("env", {}), context), repository, github)
    return outcomes


def run_github_job(runner: Runner, name: str, job: dict, workflow_env: dict, repository: Path, github: dict) -> bool:
    assert job.get("runs-on"), f"{name}: runs-on"
    machine = runner.machine(name)
    workspace = Path(machine["HOME"]).parent / "workspace"
    workspace.mkdir()
    github_env = Path(machine["TMPDIR"]) / "github_env"
    github_env.touch()
    env = {**machine, "GITHUB_REPOSITORY": github["repository"], "GITHUB_ACTOR": github["actor"],
           "GITHUB_ENV": str(github_env), "RUNNER_TEMP": machine["TMPDIR"], "GITHUB_WORKSPACE": str(workspace),
           **{k: str(v) for k, v in workflow_env.items()}, **{k: str(v) for k, v in job.get("env", {}).items()}}
    failed = False
    for step in job["steps"]:
        condition = step.get("if")
        assert condition in (None, "always()"), f"the emulator knows if: always() only, not {condition!r}"
        if failed and condition != "always()":
            continue
        uses, with_ = step.get("uses", ""), step.get("with", {})
        if uses.startswith("actions/checkout@"):
            shutil.copytree(repository, workspace, dirs_exist_ok=True)
        elif uses.startswith("actions/setup-python@"):
            pass
        elif uses.startswith("actions/upload-artifact@"):
            paths = [workspace / p.strip() for p in str(with_["path"]).splitlines() if p.strip()]
            root = paths[0] if len(paths) == 1 and paths[0].is_dir() else Path(os.path.commonpath([p.parent for p in paths]))
            assert with_["name"] not in runner.artifacts, f"two artifacts named {with_['name']}"
            store = runner.root / "artifacts" / with_["name"]
            for p in paths:
                copy_visible(p, store / p.relative_to(root) if p != root else store)
            runner.artifacts[with_["name"]] = store
        elif uses.startswith("actions/download-artifact@"):
            target = workspace / with_.get("path", ".")
            if "name" in with_:
                shutil.copytree(runner.artifacts[with_["name"]], target, dirs_exist_ok=True)
            else:
                found = [a for a in runner.artifacts if fnmatch.fnmatch(a, with_["pattern"])]
                assert found, f"no artifact matches {with_['pattern']}"
                for a in found:
                    shutil.copytree(runner.artifacts[a], target / a, dirs_exist_ok=True)
        elif uses:
            pytest.fail(f"{name}: the emulator does not know the action {uses}")
        else:
            step_env = {**env, **{k: str(v) for k, v in step.get("env", {}).items()}}
            code, _ = runner.run_lines(name, step["run"], step_env, workspace)
            failed = failed or code != 0
            for line in github_env.read_text().splitlines():  # what the step put in $GITHUB_ENV
                k, _, v = line.partition("=")
                env[k] = v
            github_env.write_text("")
    return not failed


# ---- GitLab CI


def run_gitlab(runner: Runner, path: Path, repository: Path, *, project: dict) -> dict:
    """Run a GitLab CI pipeline; returns each job instance's outcome (True: succeeded)."""
    pipeline = load(path)
    jobs = gitlab_jobs(pipeline)
    stages = pipeline.get("stages", ["test"])
    for name, job in jobs.items():
        assert job.get("stage", "test") in stages, f"{name}: stage {job.get('stage')!r} is not in stages"
        assert job.get("script"), f"{name}: a job needs a script"
    names = order(jobs)
    names.sort(key=lambda n: stages.index(jobs[n].get("stage", "test")))  # stages in order; needs checked above
    outcomes, produced = {}, {}
    for name in names:
        job = jobs[name]
        total = job.get("parallel", 1)
        assert isinstance(total, int) and total >= 1
        for index in range(1, total + 1):
            instance = f"{name} {index}/{total}" if "parallel" in job else name
            machine = runner.machine(instance)
            workspace = Path(machine["HOME"]).parent / "workspace"
            shutil.copytree(repository, workspace)
            for need in job.get("needs", []):
                for store in produced.get(need, []):
                    shutil.copytree(store, workspace, dirs_exist_ok=True)
            env = {**machine, **project, "CI_PROJECT_DIR": str(workspace)}
            if "parallel" in job:
                env.update(CI_NODE_INDEX=str(index), CI_NODE_TOTAL=str(total))
            for k, v in {**pipeline.get("variables", {}), **job.get("variables", {})}.items():
                env[k] = runner.expand(f'"{v}"', env, workspace)[0]  # GitLab expands variables in variables
            code = 0
            for item in job.get("before_script", pipeline.get("default", {}).get("before_script", [])) + job["script"]:
                code, env = runner.run_lines(instance, item, env, workspace)
                if code != 0:
                    break
            outcomes[instance] = code == 0
            artifacts = job.get("artifacts", {})
            if artifacts and (code == 0 or artifacts.get("when") == "always"):
                store = runner.root / "artifacts" / re.sub(r"[^\w.-]", "_", instance)
                for p in artifacts["paths"]:
                    if (workspace / p).exists():
                        copy_visible(workspace / p, store / p.rstrip("/"), hidden_too=True)
                produced.setdefault(name, []).append(store)
    return outcomes


# --------------------------------------------------------------------------- the class


def git(*args, cwd):
    env = {**os.environ, "GIT_AUTHOR_NAME": "s", "GIT_AUTHOR_EMAIL": "s@x", "GIT_COMMITTER_NAME": "s",
           "GIT_COMMITTER_EMAIL": "s@x", "GIT_CONFIG_NOSYSTEM": "1", "HOME": str(cwd)}
    subprocess.run(["git", *args], cwd=cwd, env=env, check=True, capture_output=True)


@dataclass(frozen=True)
class Link:
    """A symbolic link a student commits (``target`` relative to the link's folder)."""

    target: str


def student_repository(remotes: Path, path: str, files: dict) -> None:
    """A bare repository at remotes/PATH.git whose default branch holds ``files``."""
    work = remotes.parent / "pushing" / path
    work.mkdir(parents=True)
    git("init", "-q", "-b", "main", cwd=work)
    for rel, text in files.items():
        (work / rel).parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, Link):
            os.symlink(text.target, work / rel)  # committed as a link (git mode 120000)
        else:
            (work / rel).write_text(text)
    git("add", "-A", cwd=work)
    git("commit", "-q", "-m", "my work", cwd=work)
    (remotes / path).parent.mkdir(parents=True, exist_ok=True)
    git("clone", "-q", "--bare", str(work), str(remotes / f"{path}.git"), cwd=remotes)


def answers(*questions: str) -> dict:
    return {f"answers/{q}.yaml": (SOLUTIONS / f"{QUESTIONS[q]}.yaml").read_text() for q in questions}


ROSTER = "id,name,login\n0012345,Ada Lovelace,ada-gh\n0012346,Grace Hopper,ghopper\n0012347,Alan Turing,aturing\n"
CANVAS = (
    "Student,ID,SIS User ID,SIS Login ID,Section,HW4\n"
    "    Points Possible,,,,,15\n"
    '"Lovelace, Ada",501,0012345,alovelace,EE 368 001,\n'
    '"Hopper, Grace",502,0012346,ghopper,EE 368 002,\n'
    '"Turing, Alan",503,0012347,aturing,EE 368 001,\n'
)


@pytest.fixture
def course(tmp_path):
    """The course repository (problems, rosters, the list of student repositories) and the students'
    repositories on a stand-in server: ada-gh hands in both problems right, ghopper only the first,
    aturing accepted the assignment but pushed no answers/, and nobody never accepted it."""
    repo = tmp_path / "course"
    (repo / "problems").mkdir(parents=True)
    (repo / "classroom").mkdir()
    for q, name in QUESTIONS.items():
        shutil.copy(PROBLEMS / f"{name}.yaml", repo / "problems" / f"{q}.yaml")
    (repo / "classroom" / "roster.csv").write_text(ROSTER)
    (repo / "classroom" / "canvas.csv").write_text(CANVAS)
    shutil.copy(CONSTRAINTS, repo / "classroom" / "robograde-constraints.txt")
    people = {"ada-gh": answers("hw4-q1", "hw4-q2"), "ghopper": {**answers("hw4-q1"), "README.md": "hi\n"},
              "aturing": {"README.md": "soon\n"}}
    remotes = tmp_path / "server"
    remotes.mkdir()
    for login, files in people.items():
        student_repository(remotes, f"ee368-2026/hw4-{login}", files)  # GitHub Classroom: ORG/ASSIGNMENT-USERNAME
        student_repository(remotes, f"ee368-2026/hw4/{login}", files)  # GitLab: a project per student in the hw4 group
    listed = [*people, "nobody"]
    (repo / "classroom" / "hw4-repos.txt").write_text("".join(f"ee368-2026/hw4-{p}\n" for p in listed))
    (repo / "classroom" / "hw4-projects.txt").write_text("".join(f"ee368-2026/hw4/{p}\n" for p in listed))
    return repo, remotes


def canvas_rows(path: Path) -> dict:
    rows = list(csv.reader(io.StringIO(path.read_text(), newline="")))
    assert rows[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "HW4"]
    assert rows[1][0] == "Points Possible"
    return {r[2]: r[5] for r in rows[2:]}


EXPECTED = {"0012345": points("seed-q1-one-link") + points("seed-q2-pr"), "0012346": points("seed-q1-one-link"), "0012347": 0.0}


def run_grade_of_record(platform: str, tmp_path: Path, course, record_key: str) -> tuple[Runner, dict, Path]:
    repo, remotes = course
    runner = Runner(tmp_path / f"ci-{platform}", secrets={"CLASSROOM_TOKEN": "t0ken", "ROBOGRADE_SECRET": secrets.token_hex(32),
                                                           "ROBOGRADE_RECORD_KEY": record_key})
    if platform == "github":
        outcomes = run_github(runner, GRADE_OF_RECORD["github"], repo, github={
            "repository": "ee368-2026/ee368-course", "actor": "the-instructor", "server_url": remotes.as_uri()})
    else:
        runner.platform_env = {"CI_PROJECT_PATH": "ee368-2026/course", "GITLAB_USER_LOGIN": "the-instructor",
                               "CI_SERVER_URL": remotes.as_uri(), "CI_PIPELINE_SOURCE": "web",
                               **{k: v for k, v in runner.secrets.items() if k != "CLASSROOM_TOKEN"}, "CLASS_READ_TOKEN": "t0ken"}
        outcomes = run_gitlab(runner, GRADE_OF_RECORD["gitlab"], repo, project={})
    return runner, outcomes, runner.root


# --------------------------------------------------------------------------- the files themselves


@pytest.mark.parametrize("path", [*SELF_CHECK.values(), *GRADE_OF_RECORD.values()], ids=lambda p: p.name)
def test_workflow_files_are_valid_and_install_a_pinned_robograde(path):
    data = load(path)
    jobs = github_jobs(data) if path.name.endswith(".github.yml") else gitlab_jobs(data)
    assert jobs
    text = path.read_text()
    wheel = re.search(r"ROBOGRADE_WHEEL: (\S+)", text).group(1)
    # a pinned package, its bytes checked by pip (the URL's #sha256=), its dependencies' versions pinned
    assert re.fullmatch(rf"https://\S+/robograde-{re.escape(__version__)}-py3-none-any\.whl#sha256=[0-9a-f]{{64}}", wheel)
    assert re.search(r"ROBOGRADE_CONSTRAINTS: \S+/robograde-constraints\.txt", text)
    installs = [line for line in script_lines(path) if "pip install" in line]
    assert installs and all(line == INSTALL for line in installs)
    pythons = re.findall(r'python-version: "([\d.]+)"|image: python:([\d.]+)', text)
    assert {a or b for a, b in pythons} == {"3.11"}  # one Python everywhere: the same wheels of numpy, sympy...
    for who in ("GITHUB_ACTOR", "github.actor", "GITLAB_USER_LOGIN", "CI_COMMIT_AUTHOR", "GITLAB_USER_NAME"):
        assert who not in text  # a student is never "whoever pushed"


@pytest.mark.parametrize("path", SELF_CHECK.values(), ids=lambda p: p.name)
def test_self_checks_use_sealed_packs_never_the_problems(path):
    lines = robograde_lines(path)
    assert lines and all(re.match(r"robograde check course/\S+\.rgpack answers/\S+\.yaml ", line) for line in lines)
    assert "problems/" not in "\n".join(script_lines(path))
    assert "SELF-CHECK" in path.read_text() and "NOT a grade" in path.read_text()


def test_the_github_grade_of_record_is_a_matrix_of_shards_merged_then_exported():
    jobs = github_jobs(load(GRADE_OF_RECORD["github"]))
    shards = jobs["grade"]["strategy"]["matrix"]["shard"]
    assert shards == list(range(1, len(shards) + 1)) and len(shards) > 1
    assert jobs["grade"]["needs"] == "collect" and jobs["gradebook"]["needs"] == "grade"
    uploads = [s for s in jobs["grade"]["steps"] if s.get("uses", "").startswith("actions/upload-artifact@")]
    assert [s["with"]["name"] for s in uploads] == ["shard-${{ matrix.shard }}"]
    downloads = [s for s in jobs["gradebook"]["steps"] if s.get("uses", "").startswith("actions/download-artifact@")]
    assert [s["with"]["pattern"] for s in downloads] == ["shard-*"]
    commands = robograde_lines(GRADE_OF_RECORD["github"])
    assert [c.split()[1] for c in commands] == ["grade", "merge", "export"]
    assert '--shard "$SHARD/$SHARDS"' in commands[0]


def test_the_gitlab_grade_of_record_is_parallel_shards_merged_then_exported():
    jobs = gitlab_jobs(load(GRADE_OF_RECORD["gitlab"]))
    assert isinstance(jobs["grade"]["parallel"], int) and jobs["grade"]["parallel"] > 1
    assert jobs["grade"]["needs"] == ["collect"] and jobs["gradebook"]["needs"] == ["grade"]
    assert jobs["grade"]["artifacts"]["paths"] == ["shards/"]
    commands = robograde_lines(GRADE_OF_RECORD["gitlab"])
    assert [c.split()[1] for c in commands] == ["grade", "merge", "export"]
    assert '--shard "$CI_NODE_INDEX/$CI_NODE_TOTAL"' in commands[0]


# --------------------------------------------------------------------------- the id, where the platform puts it


@pytest.mark.parametrize("platform,variables,expected", [
    ("github", {"GITHUB_REPOSITORY": "ee368-2026/hw4-ada-gh", "ASSIGNMENT_PREFIX": "hw4-"}, "ada-gh"),
    ("github", {"GITHUB_REPOSITORY": "ee368-2026/hw4-hw4-fan", "ASSIGNMENT_PREFIX": "hw4-"}, "hw4-fan"),
    ("gitlab", {"CI_PROJECT_PATH": "ee368-2026/hw4/ada-gh"}, "ada-gh"),
    ("gitlab", {"CI_PROJECT_PATH": "ee368-2026/sub/hw4/grace.h"}, "grace.h"),
])
def test_the_student_id_is_the_repository_or_project_name_not_the_pusher(tmp_path, platform, variables, expected):
    data = load(SELF_CHECK[platform])
    if platform == "github":
        snippet = next(s["run"] for s in data["jobs"]["self-check"]["steps"] if "GITHUB_REPOSITORY" in s.get("run", ""))
    else:
        snippet = next(item for item in data["self-check"]["before_script"] if "CI_PROJECT_PATH" in item)
    github_env = tmp_path / "github_env"
    github_env.touch()
    env = {"PATH": os.environ["PATH"], "GITHUB_ENV": str(github_env), "GITHUB_ACTOR": "someone-else",
           "GITLAB_USER_LOGIN": "someone-else", **variables}
    p = subprocess.run([BASH, "-eo", "pipefail", "-c", f"{snippet}\necho \"${{STUDENT:-}}\""], env=env, capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    student = github_env.read_text().strip().removeprefix("STUDENT=") if platform == "github" else p.stdout.strip()
    assert student == expected


# --------------------------------------------------------------------------- the self-check, run


def instructor_seal_lines() -> list[str]:
    """The instructor's commands of docs/ci.md that make the student template (a ```sh block)."""
    blocks = re.findall(r"```sh\n(.*?)```", DOC.read_text(), flags=re.DOTALL)
    block = next(b for b in blocks if "robograde seal" in b)
    return [line for line in block.splitlines() if line.strip() and not line.startswith("#")]


@pytest.fixture
def template(tmp_path, course):
    """The student template, made by running docs/ci.md's instructor commands in the course repository."""
    repo, _ = course
    runner = Runner(tmp_path / "instructor")
    env = runner.machine("instructor")
    code, _ = runner.run_lines("instructor", "\n".join(instructor_seal_lines()), env, repo)
    assert code == 0, runner.logs
    template = repo / "template"
    assert sorted(p.name for p in (template / "course").iterdir()) == ["hw4-q1.rgpack", "hw4-q2.rgpack", "robograde-constraints.txt"]
    return template


@needs_packs
def test_the_instructors_packs_hold_no_answer_key(template):
    for pack in (template / "course").glob("*.rgpack"):
        result = CliRunner().invoke(cli, ["solve", str(pack)])
        assert result.exit_code == 2 and "no answer key" in result.output


def student_repo(template: Path, tmp_path: Path, files: dict) -> Path:
    repo = tmp_path / "student-repo"
    shutil.copytree(template, repo)
    for rel, text in files.items():
        (repo / rel).parent.mkdir(parents=True, exist_ok=True)
        (repo / rel).write_text(text)
    return repo


def run_self_check(platform: str, tmp_path: Path, repo: Path) -> Runner:
    runner = Runner(tmp_path / f"ci-{platform}")
    if platform == "github":
        outcomes = run_github(runner, SELF_CHECK["github"], repo, github={
            "repository": "ee368-2026/hw4-ada-gh", "actor": "a-teaching-assistant", "server_url": "https://github.com"})
    else:
        runner.platform_env = {"CI_PROJECT_PATH": "ee368-2026/hw4/ada-gh", "GITLAB_USER_LOGIN": "a-teaching-assistant"}
        outcomes = run_gitlab(runner, SELF_CHECK["gitlab"], repo, project={})
    runner.outcome = all(outcomes.values())
    return runner


@needs_packs
@pytest.mark.parametrize("platform", ["github", "gitlab"])
def test_self_check_passes_when_every_answer_is_right(template, tmp_path, platform):
    runner = run_self_check(platform, tmp_path, student_repo(template, tmp_path, answers("hw4-q1", "hw4-q2")))
    assert runner.outcome, runner.logs
    checks = [i for i in runner.invocations if i.argv[0] == "check"]
    assert len(checks) == 2 and all(i.exit_code == 0 for i in checks)
    assert all(i.argv[i.argv.index("--student") + 1] == "ada-gh" for i in checks)  # the repository's student
    assert all("(numeric)" in i.output for i in checks)  # graded at the pack's points: no key in the repository
    wheel = re.search(r"ROBOGRADE_WHEEL: (\S+)", SELF_CHECK[platform].read_text()).group(1)
    assert runner.installs == [["--constraint", "course/robograde-constraints.txt", wheel]]


@needs_packs
@pytest.mark.parametrize("platform", ["github", "gitlab"])
def test_self_check_fails_on_a_wrong_answer(template, tmp_path, platform):
    files = answers("hw4-q1", "hw4-q2")
    files["answers/hw4-q2.yaml"] = files["answers/hw4-q2.yaml"].replace('["m1 + m2", 0]', '["m1", 0]')
    runner = run_self_check(platform, tmp_path, student_repo(template, tmp_path, files))
    assert not runner.outcome
    assert [i.exit_code for i in runner.invocations if i.argv[0] == "check"] == [0, 1]


@needs_packs
def test_github_self_check_reports_every_question_even_after_a_wrong_one(template, tmp_path):
    files = answers("hw4-q1", "hw4-q2")
    files["answers/hw4-q1.yaml"] = files["answers/hw4-q1.yaml"].replace('"4*C"', '"3*C"')
    runner = run_self_check("github", tmp_path, student_repo(template, tmp_path, files))
    assert not runner.outcome
    assert [i.exit_code for i in runner.invocations if i.argv[0] == "check"] == [1, 0]


# --------------------------------------------------------------------------- the grade of record, run


@pytest.mark.parametrize("platform", ["github", "gitlab"])
def test_grade_of_record_collects_shards_merges_and_exports_the_class(tmp_path, course, platform):
    runner, outcomes, root = run_grade_of_record(platform, tmp_path, course, secrets.token_hex(32))
    assert all(outcomes.values()), (outcomes, runner.logs)
    grades = [i for i in runner.invocations if i.argv[0] == "grade"]
    assert [i.argv[i.argv.index("--shard") + 1] for i in grades] == ["1/3", "2/3", "3/3"]
    merged = next(i for i in runner.invocations if i.argv[0] == "merge")
    assert len([a for a in merged.argv if "shard" in a or a.startswith("shards/")]) == 3  # every shard's folder
    gradebook = next(p for p in (root / "artifacts").rglob("canvas-hw4.csv"))
    assert {sid: float(v) for sid, v in canvas_rows(gradebook).items()} == EXPECTED
    junit = (gradebook.parent / "junit.xml").read_text()
    assert junit.count("<testsuite ") == 3  # the roster's three students
    collected = (next((root / "artifacts").rglob("collected.csv"))).read_text().splitlines()
    assert [row.split(",")[0] for row in collected[1:]] == ["ada-gh", "ghopper", "aturing"]  # nobody: no repository
    assert "nobody" in runner.logs["collect"] and "aturing" in runner.logs["collect"]  # both reported


def test_both_platforms_give_the_same_gradebook(tmp_path, course):
    key = secrets.token_hex(32)
    files = []
    for platform in ("github", "gitlab"):
        _, outcomes, root = run_grade_of_record(platform, tmp_path, course, key)
        assert all(outcomes.values())
        files.append(next((root / "artifacts").rglob("canvas-hw4.csv")).read_bytes())
    assert files[0] == files[1]


@pytest.mark.parametrize("platform", ["github", "gitlab"])
def test_without_the_shared_record_key_the_gradebook_refuses_the_shards(tmp_path, course, platform):
    runner, _, root = run_grade_of_record(platform, tmp_path, course, "")
    export = next(i for i in runner.invocations if i.argv[0] == "export")
    assert export.exit_code == 2 and "signed with this user's key" in export.output
    assert not list((root / "artifacts").rglob("canvas-hw4.csv"))


# --------------------------------------------------------------------------- what the collected class must keep

MALLORY = "0012348"


@pytest.fixture
def course_with_a_link_and_a_hidden_file(course):
    """``course`` plus mallory, on both rosters: her answers/hw4-q1.yaml is a symbolic link that,
    once collected into class/mallory/, points at ada-gh's collected file (../ada-gh/hw4-q1.yaml),
    and her hw4-q2 answer is a hidden file (answers/.hw4-q2.yaml): neither may be graded, and both
    must be listed as not graded."""
    repo, remotes = course
    files = {"answers/hw4-q1.yaml": Link("../ada-gh/hw4-q1.yaml"), "answers/.hw4-q2.yaml": answers("hw4-q2")["answers/hw4-q2.yaml"]}
    student_repository(remotes, "ee368-2026/hw4-mallory", files)
    student_repository(remotes, "ee368-2026/hw4/mallory", files)
    classroom = repo / "classroom"
    with open(classroom / "roster.csv", "a") as handle:
        handle.write(f"{MALLORY},Mallory Mallet,mallory\n")
    with open(classroom / "canvas.csv", "a") as handle:
        handle.write(f'"Mallet, Mallory",504,{MALLORY},mmallet,EE 368 001,\n')
    with open(classroom / "hw4-repos.txt", "a") as handle:
        handle.write("ee368-2026/hw4-mallory\n")
    with open(classroom / "hw4-projects.txt", "a") as handle:
        handle.write("ee368-2026/hw4/mallory\n")
    return repo, remotes


@pytest.mark.parametrize("platform", ["github", "gitlab"])
def test_a_symlinked_answer_never_scores_a_classmates_work_and_a_hidden_file_is_reported(tmp_path, course_with_a_link_and_a_hidden_file,
                                                                                         platform):
    runner, outcomes, root = run_grade_of_record(platform, tmp_path, course_with_a_link_and_a_hidden_file, secrets.token_hex(32))
    assert all(outcomes.values()), (outcomes, runner.logs)
    gradebook = next(p for p in (root / "artifacts").rglob("canvas-hw4.csv"))
    scores = {sid: float(v) for sid, v in canvas_rows(gradebook).items()}
    assert scores == {**EXPECTED, MALLORY: 0.0}  # ada-gh's file, reached through mallory's link, is not mallory's
    summary = (gradebook.parent / "summary.md").read_text().replace("\\", "")  # markdown escapes removed
    not_graded = summary.split("## Files not graded", 1)[1].split("\n## ", 1)[0]
    assert f"- mallory/hw4-q1.yaml ({MALLORY}): a symbolic link" in not_graded, summary
    assert f"- mallory/.hw4-q2.yaml ({MALLORY}): hidden file" in not_graded, summary
    assert "mallory" in runner.logs["collect"] and "symbolic link" in runner.logs["collect"]  # reported when collected


def test_the_constraints_pin_every_package_robograde_needs_at_the_tested_versions():
    """Every package setup.cfg's install_requires needs, directly or through another, pinned with ``==``
    at the version this test suite runs with: the self-check, the grader and a regrade compute alike."""
    config = configparser.ConfigParser()
    config.read(ROOT / "setup.cfg")
    todo = [line.strip() for line in config["options"]["install_requires"].splitlines() if line.strip()]
    needed: dict[str, str] = {}
    while todo:
        name = re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", todo.pop()).group(0)
        key = re.sub(r"[-_.]+", "-", name).lower()
        if key not in needed:
            needed[key] = importlib.metadata.version(name)
            todo += [r for r in importlib.metadata.requires(name) or [] if ";" not in r]
    pins = dict(line.split("==") for line in CONSTRAINTS.read_text().splitlines() if line and not line.startswith("#"))
    pins = {re.sub(r"[-_.]+", "-", k).lower(): v for k, v in pins.items()}
    assert set(pins) == set(needed), "regenerate the constraints: the dependencies of setup.cfg changed"
    if sys.version_info[:2] != (3, 11) and pins != needed:  # make installs the pins when they install on this Python
        pytest.skip(f"the pins are for Python 3.11, the recipes' Python; this is {sys.version.split()[0]}, "
                    "where make installed the newest versions instead")
    assert pins == needed, ("the test environment is not the pinned one: make installs it with "
                            f"{CONSTRAINTS.relative_to(ROOT)} (rebuild .venv), or regenerate the pins")
