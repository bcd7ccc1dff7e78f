"""The paper as data: its cases, comparisons, figures and claims (``data/paper_claims.yaml``),
and the verdict words."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence


from bench.resources import PAPER_FILE
from bench.config.yaml_text import parse_yaml

HOLDS, PARTIAL, FAILS = "holds", "partially", "does not hold"
UNAVAILABLE = "not available in this tree"
NOT_RUN = "not run"
NOT_JUDGED = "cannot be judged (case failed)"


# ----------------------------------------------------------------------------- the paper
def load_paper(path: str | Path = PAPER_FILE) -> dict:
    """The cases, comparisons, figures and claims of ``data/paper_claims.yaml``."""
    data = parse_yaml(Path(path).read_text())
    for key in ("cases", "comparisons", "figures", "claims"):
        data.setdefault(key, [])
    data.setdefault("sections", {})
    return data


def select_cases(paper: Mapping, selectors: Sequence[str] | None) -> list[dict]:
    """The cases named by ``selectors`` (case names or groups, e.g. ``simple``); all if None.

    Raises
    ------
    ValueError
        For a selector that names no case or group.
    """
    cases = list(paper["cases"])
    if not selectors:
        return cases
    known = {c["name"] for c in cases} | {c.get("group") for c in cases}
    unknown = [s for s in selectors if s not in known]
    if unknown:
        raise ValueError(f"--cases {', '.join(unknown)}: no such case or group "
                         f"(cases: {', '.join(c['name'] for c in cases)}; "
                         f"groups: {', '.join(sorted({c.get('group', '') for c in cases}))})")
    return [c for c in cases if c["name"] in selectors or c.get("group") in selectors]
