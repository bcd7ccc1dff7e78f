"""YAML text to Python objects, the one way the bench parses YAML.

PyYAML's wheels carry libyaml's C parser (``yaml.CSafeLoader``): it reads the same
documents into the same objects as the pure-Python ``SafeLoader``, many times faster,
and ``bench reproduce`` reads scenario and claims files a few hundred times.  Where
PyYAML was built without libyaml the pure-Python loader is used.  Both are safe
loaders (plain data only) and raise :class:`yaml.YAMLError` with the line and column.
"""

from __future__ import annotations

from typing import Any

import yaml

#: libyaml's safe loader when PyYAML has it, else the pure-Python one
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

YAMLError = yaml.YAMLError


def parse_yaml(text: str) -> Any:
    """The Python object of the YAML document ``text`` (``None`` for an empty one).

    Raises
    ------
    yaml.YAMLError
        For text that is not one valid YAML document.
    """
    return yaml.load(text, Loader=SAFE_LOADER)
