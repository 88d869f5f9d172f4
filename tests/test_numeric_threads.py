"""The robograde command runs numpy's numeric libraries on one thread unless the user chose otherwise."""

import os

import pytest

from robograde import commands


@pytest.fixture(autouse=True)
def _restored(monkeypatch):
    """main() sets all three: each is restored to what it was when the test ends."""
    for name in commands._ONE_THREAD:
        monkeypatch.setenv(name, "placeholder")
        monkeypatch.delenv(name)


@pytest.mark.parametrize("name", commands._ONE_THREAD)
def test_command_sets_one_thread_when_unset(name):
    with pytest.raises(SystemExit) as done:
        commands.main(["--version"])
    assert done.value.code == 0
    assert os.environ[name] == "1"


def test_command_keeps_a_thread_count_the_user_set(monkeypatch):
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    with pytest.raises(SystemExit):
        commands.main(["--version"])
    assert os.environ["OPENBLAS_NUM_THREADS"] == "4"
