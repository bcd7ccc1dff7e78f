"""What kind of bench file a YAML mapping is, so that one given in the wrong place is named
for what it is (``bench run sweep.yaml``: "a sweep file; run it with bench sweep") instead of
refused key by key.

A kind is known by the top-level keys only its files carry (the schemas: scenario
:mod:`bench.config.scenario`, sweep :mod:`bench.studies.sweep.schema`, failure set
:mod:`bench.config.failure_sets`, requirements :mod:`bench.analysis.requirements`).
"""

from __future__ import annotations

from typing import Mapping

#: kind -> (the top-level keys that mark it, how it is used)
KINDS = {
    "scenario": ({"plant", "controller", "command", "extends", "dt_s", "duration_s"},
                 "fly it with bench run"),
    "sweep file": ({"base", "grid", "random"}, "run it with bench sweep"),
    "failure-set file": ({"cases"}, "give it to bench evaluate --failures"),
    "requirements file": ({"requirements"}, "name it in a scenario's 'requirements:' key or in "
                                            "bench evaluate --requirements"),
}


def file_kind(data: Mapping) -> str | None:
    """The kind of bench file ``data`` is (a key of :data:`KINDS`), or None.

    Tried in the order of :data:`KINDS`: a scenario may name a requirements file, and a
    sweep may list ``cases``, so their own keys decide first; a ``requirements`` key marks a
    requirements file only as a mapping (a scenario fragment may name one by ``requirements``).
    """
    keys = set(data) if isinstance(data, Mapping) else set()
    if "requirements" in keys and not isinstance(data["requirements"], Mapping):
        keys.discard("requirements")    # a scenario's requirements: flight names a file
    return next((kind for kind, (marks, _) in KINDS.items() if keys & marks), None)


def wrong_kind(data: Mapping, source: str, expected: str) -> str | None:
    """One line for a file of another kind than ``expected`` (a key of :data:`KINDS`), or None
    when it is that kind or none known."""
    kind = file_kind(data)
    if kind is None or kind == expected:
        return None
    return (f"{source}: this is a {kind} ({KINDS[kind][1]}), not a {expected} "
            f"(its top-level keys: {', '.join(sorted(map(str, data)))})")
