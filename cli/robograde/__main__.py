"""``python -m robograde``: the same as the ``robograde`` command."""

from .commands import main

main()
