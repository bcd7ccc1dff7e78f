"""Shared fixtures: keep every test's files in its own temporary directory.

At the end of a run, one line says how many browser tests of the interactive view skipped
and why (``pytest -q`` shows no skip reasons), so a run without Chromium does not pass for
a run that tested the view.
"""

import matplotlib

matplotlib.use("Agg")

#: the start of every browser test's skip reason (tests/test_html_view.py)
BROWSER_SKIP = "browser test:"


def _skip_reason(report) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        return str(longrepr[2]).removeprefix("Skipped: ")
    return str(longrepr)


def pytest_terminal_summary(terminalreporter):
    reasons = [_skip_reason(r) for r in terminalreporter.stats.get("skipped", [])]
    browser = [r.split(BROWSER_SKIP, 1)[1].strip() for r in reasons if BROWSER_SKIP in r]
    if browser:
        terminalreporter.write_line(
            f"NOTE: {len(browser)} browser tests of the interactive view (bench view) skipped, so the "
            f"page was not tested in a browser: {'; '.join(dict.fromkeys(browser))}", yellow=True)
