"""The robograde command runs numpy's numeric libraries on one thread unless the user chose otherwise."""

import os

import pytest

from robograde import commands


@pytest.mark.parametrize("name", commands._ONE_THREAD)
def test_command_sets_one_thread_when_unset(monkeypatch, name):
    monkeypatch.setenv(name, "placeholder")  # so that the test's end restores what was there before
    monkeypatch.delenv(name)
    with pytest.raises(SystemExit) as done:
        commands.main(["--version"])
    assert done.value.code == 0
    assert os.environ[name] == "1"


def test_command_keeps_a_thread_count_the_user_set(monkeypatch):
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    with pytest.raises(SystemExit):
        commands.main(["--version"])
    assert os.environ["OPENBLAS_NUM_THREADS"] == "4"
