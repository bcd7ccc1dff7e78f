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

One restriction: a key given twice in one mapping is an error (YAML forbids it; PyYAML
keeps the last one silently).  And the values are JSON's: a date (``2020-01-01``) is read as
its text, and ``!!binary``, ``!!set``, ``!!omap`` and ``!!pairs`` are refused.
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
    :data:`EXPONENT_FLOAT` read as floats and a key given twice in one mapping refused."""

    def construct_mapping(self, node, deep=False):
        """A mapping whose keys are unique: YAML says so, PyYAML keeps the last silently, so
        ``duration_s: 2`` then ``duration_s: 3`` would fly 3 s.  Keys merged in with ``<<``
        may be overridden, as YAML intends."""
        if isinstance(node, yaml.MappingNode):
            first: dict[Any, Any] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge" or not isinstance(key_node, yaml.ScalarNode):
                    continue
                key = self.construct_object(key_node)
                if key in first:
                    mark = key_node.start_mark
                    raise yaml.constructor.ConstructorError(   # one line: both places, no marks
                        problem=f"line {mark.line + 1}, column {mark.column + 1}: the key {key!r} is "
                                f"given twice (first on line {first[key].line + 1})")
                first[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


_BenchLoader.add_implicit_resolver("tag:yaml.org,2002:float", EXPONENT_FLOAT, list("-+0123456789."))


def _timestamp_as_text(loader, node):
    """A YAML 1.1 timestamp (``2020-01-01``) is the text as written: YAML 1.2 and JSON have no
    dates, and a date (``datetime.date``) in a free-form value could not be written to the
    run's JSON summary."""
    return loader.construct_scalar(node)


def _no_such_value(loader, node):
    """Refuse a YAML type the bench has no use for and cannot write back to JSON: ``!!binary``
    (bytes), ``!!set``, ``!!omap``, ``!!pairs``.  ``description: !!binary ...`` flew and then
    raised a TypeError writing the log's metadata."""
    mark = node.start_mark
    raise yaml.constructor.ConstructorError(
        problem=f"line {mark.line + 1}, column {mark.column + 1}: a YAML !!{node.tag.rsplit(':', 1)[-1]} "
                f"value; a bench file holds numbers, text, true/false, lists and mappings only")


_BenchLoader.add_constructor("tag:yaml.org,2002:timestamp", _timestamp_as_text)
for _tag in ("binary", "set", "omap", "pairs"):
    _BenchLoader.add_constructor(f"tag:yaml.org,2002:{_tag}", _no_such_value)

#: The loader :func:`parse_yaml` uses.
SAFE_LOADER = _BenchLoader


def describe_error(exc: yaml.YAMLError, text: str) -> str:
    """One line for a YAML error of ``text``: where (line and column, from 1), what PyYAML
    found, and what it was reading then.  PyYAML's own text spans four or more lines (the
    marks, with ``in "<unicode string>"``).  A tab where YAML reads indentation is named as
    such, and a second document (``---``) as what it is: a bench file is one document."""
    problem = getattr(exc, "problem", None)
    if problem is None:
        return " ".join(str(exc).split())
    mark, context = getattr(exc, "problem_mark", None), getattr(exc, "context", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    if "found another document" in problem:
        return (f"{where}a second YAML document (after '---'): a bench file is one document; "
                f"remove the '---' line or make the second document a file of its own")
    lines = text.splitlines()
    at = lines[mark.line][mark.column:mark.column + 1] if mark is not None and mark.line < len(lines) else ""
    hint = " (a tab: YAML indents with spaces only)" if at == "\t" else ""
    cmark = getattr(exc, "context_mark", None)
    within = (f" ({context}{f' begun at line {cmark.line + 1}, column {cmark.column + 1}' if cmark else ''})"
              if context and "scanning for the next token" not in context else "")
    return f"{where}{problem}{hint}{within}"


def parse_yaml(text: str) -> Any:
    """The Python object of the YAML document ``text`` (``None`` for an empty one).

    Raises
    ------
    yaml.YAMLError
        For text that is not one valid YAML document.
    """
    return yaml.load(text, Loader=SAFE_LOADER)
