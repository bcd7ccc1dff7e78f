"""``python -m bench ...``: the ``bench`` command, as ``python -m bench.cli`` is."""

from bench.cli.app import console_main

console_main()
