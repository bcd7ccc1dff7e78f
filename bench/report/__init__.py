"""Reproducing the paper: run its cases, compare each pair, judge its claims, write the report.

The cases, figures, claims and the paper's numbers are data
(``data/paper_claims.yaml``, read by :mod:`bench.report.paper`); one module per job::

    cases      run one case, one comparison, one ablation
    verdicts   one function per claim ``kind`` (:data:`VERDICTS`), judged from the logs
    render     report.md / report.html
    reproduce  all of it on local workers, published whole

    from bench.report import reproduce
    rep = reproduce("reproduce")            # every case; report.md in reproduce/
    [(c.claim["id"], c.verdict) for c in rep.claims]

A case whose scenario file is not in this tree is reported as such; its
figures and claims say "not available in this tree".
"""

from bench.report.cases import CaseResult, ComparisonResult
from bench.report.paper import (FAILS, HOLDS, NOT_JUDGED, NOT_RUN, PAPER_FILE, PARTIAL, UNAVAILABLE,
                                load_paper, select_cases)
from bench.report.render import Reproduction
from bench.report.reproduce import reproduce
from bench.report.verdicts import VERDICTS, ClaimVerdict, evaluate_claims

__all__ = ["CaseResult", "ClaimVerdict", "ComparisonResult", "FAILS", "HOLDS", "NOT_JUDGED", "NOT_RUN",
           "PAPER_FILE", "PARTIAL", "Reproduction", "UNAVAILABLE", "VERDICTS", "evaluate_claims",
           "load_paper", "reproduce", "select_cases"]
