"""``python -m bench.cli ...``: the ``bench`` command."""

from bench.cli.app import console_main

console_main()
