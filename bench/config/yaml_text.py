"""YAML text to Python objects, the one way the bench parses YAML.

PyYAML's wheels carry libyaml's C parser (``yaml.CSafeLoader``): it reads the same
documents into the same objects as the pure-Python ``SafeLoader``, many times faster,
and ``bench reproduce`` reads scenario and claims files a few hundred times.  Where
PyYAML was built without libyaml the pure-Python loader is used.  Both are safe
loaders (plain data only) and raise :class:`yaml.YAMLError` with the line and column.

One addition to YAML 1.1: a plain scalar in exponent notation without a dot or
without a sign in the exponent (``1e-3``, ``1E5``, ``.5e2``, ``2.e+4``) is a float.
YAML 1.1 (PyYAML's) reads those as text, so the ``1e-3`` a MATLAB or Python user
writes in a gain matrix would be refused as a non-numeric entry; YAML 1.2 and JSON
read it as the number.  A quoted ``"1e-3"`` stays text.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

YAMLError = yaml.YAMLError

#: Exponent notation YAML 1.1 leaves as text: digits with an optional dot, or a dot and
#: digits, then e/E, an optional sign and digits (underscores allowed, as YAML 1.1 floats).
EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")


class _BenchLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """libyaml's safe loader when PyYAML has it (else the pure-Python one), with
    :data:`EXPONENT_FLOAT` read as floats."""


_BenchLoader.add_implicit_resolver("tag:yaml.org,2002:float", EXPONENT_FLOAT, list("-+0123456789."))

#: The loader :func:`parse_yaml` uses.
SAFE_LOADER = _BenchLoader


def parse_yaml(text: str) -> Any:
    """The Python object of the YAML document ``text`` (``None`` for an empty one).

    Raises
    ------
    yaml.YAMLError
        For text that is not one valid YAML document.
    """
    return yaml.load(text, Loader=SAFE_LOADER)
