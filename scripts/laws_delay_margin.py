"""Time-delay margin against adaptation rate for each adaptive law, at 300 and 600 ft/s.

Run: ``python scripts/laws_delay_margin.py [--out DIR] [--workers N]`` (about 20 minutes on
2 cores).  For each law, each rate of a grid spanning two decades or more, and each speed,
``bench.studies.delay_margin.delay_margins`` finds the margin of the shipped flying-wing scenario of
that law with the rate set; the undelayed run gives the tracking error.  Writes
``laws_delay_margin.csv`` and ``laws_delay_margin.png`` (undelayed peak tracking error
against delay margin, one curve per law and speed: the trade an engineer picks from) into
``--out`` (default ``data/investigation`` and ``docs/figures``).

The rates: the NN's ``gamma1 = gamma2`` (shipped 10), MRAC's ``gamma`` (shipped 10), and
L1's gradient-form ``gamma`` (the piecewise-constant default adapts at the sample rate, the
fastest there is: it is the grid's last point, ``inf``).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: law -> (scenario stem, the key(s) of its rate, the rates flown)
LAWS = {
    "sharma_calise_nn": ("augmented", ("nn.gamma1", "nn.gamma2"), (1.0, 3.0, 10.0, 30.0, 100.0)),
    "mrac": ("mrac", ("mrac.gamma",), (1.0, 3.0, 10.0, 30.0, 100.0, 300.0)),
    "l1": ("l1", ("l1.adaptation.gamma",), (10.0, 100.0, 1e3, 1e4, 1e5, math.inf)),
}
SPEEDS = (300, 600)
FIELDS = ("law", "speed_fps", "rate", "status", "margin_ms", "first_failing_ms",
          "undelayed_peak_error_pct", "undelayed_rms_error_rad", "baseline_margin_ms",
          "baseline_undelayed_peak_error_pct")


def _overrides(law: str, rate: float) -> dict:
    _, keys, _ = LAWS[law]
    if law == "l1":
        if math.isinf(rate):
            return {"l1.adaptation": {"type": "piecewise_constant"}}
        return {"l1.adaptation": {"type": "gradient", "gamma": rate}}
    return {key: rate for key in keys}


def one_point(job: tuple[str, int, float]) -> dict:
    from bench.studies.delay_margin import delay_margins
    law, speed, rate = job
    stem = LAWS[law][0]
    result = delay_margins(f"flying_wing_{speed}_{stem}", _overrides(law, rate),
                           variants=("augmented",))
    m = result["variants"]["augmented"]
    zero = next(t for t in m["trials"] if t["delay_steps"] == 0) if any(
        t["delay_steps"] == 0 for t in m["trials"]) else None
    if zero is None:       # the bisection did not fly delay 0: fly it
        from dataclasses import asdict
        from bench.studies.delay_margin import fly
        zero = asdict(fly(f"flying_wing_{speed}_{stem}", _overrides(law, rate), 0, result["dt_s"]))
    return {"law": law, "speed_fps": speed, "rate": rate, "status": m["status"],
            "margin_ms": 1e3 * m["margin_s"],
            "first_failing_ms": None if m["first_failing_s"] is None else 1e3 * m["first_failing_s"],
            "undelayed_peak_error_pct": zero["peak_tracking_error_pct"],
            "undelayed_rms_error_rad": zero["rms_tracking_error"]}


def figure(rows: list[dict], baselines: dict, path: Path) -> None:
    """Undelayed peak tracking error against delay margin, one curve per law and speed; a
    rate whose undelayed loop already fails (no margin) is an x on the top edge, named."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    colors = {"sharma_calise_nn": "tab:red", "mrac": "tab:blue", "l1": "tab:green"}
    names = {"sharma_calise_nn": "paper's NN (gamma1 = gamma2)", "mrac": "MRAC + projection (gamma)",
             "l1": "L1 (gradient gamma; inf = piecewise constant)"}
    for ax, speed in zip(axes, SPEEDS):
        here = [r for r in rows if r["speed_fps"] == speed]
        flying = [r for r in here if r["status"] != "fails_without_delay"]
        top = 1.25 * max(max(r["undelayed_peak_error_pct"] for r in flying),
                         baselines[speed]["undelayed_peak_error_pct"])
        for law in LAWS:
            pts = sorted((r for r in flying if r["law"] == law), key=lambda r: r["rate"])
            ax.plot([r["margin_ms"] for r in pts], [r["undelayed_peak_error_pct"] for r in pts],
                    "o-", color=colors[law], label=names[law])
            for r in pts:
                ax.annotate("inf" if math.isinf(r["rate"]) else f"{r['rate']:g}",
                            (r["margin_ms"], r["undelayed_peak_error_pct"]), fontsize=7,
                            xytext=(4, 4), textcoords="offset points", color=colors[law])
            failed = [r for r in here if r["law"] == law and r["status"] == "fails_without_delay"]
            if failed:
                ax.plot([0.0], [top * 0.97], "x", color=colors[law], ms=9, mew=2)
                ax.annotate("no margin at " + ", ".join(f"{r['rate']:g}" for r in failed),
                            (0.0, top * 0.97), xytext=(8, -12 * (list(LAWS).index(law) + 1)),
                            textcoords="offset points", fontsize=7, color=colors[law])
        b = baselines[speed]
        ax.plot([b["margin_ms"]], [b["undelayed_peak_error_pct"]], "ks", ms=7, label="baseline (no law)")
        ax.set_ylim(0.0, top)
        ax.set_xlim(left=-0.04 * b["margin_ms"] * 1.1, right=1.1 * b["margin_ms"])
        ax.set_xlabel("time-delay margin [ms]")
        ax.set_ylabel("peak |alpha - alpha_model|, no delay [% of peak]")
        ax.set_title(f"flying wing, {speed} ft/s: labels are the adaptation rate", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[1].legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _write_csv(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def _read_csv(path: Path) -> tuple[list[dict], dict]:
    rows = []
    with open(path) as fh:
        for r in csv.DictReader(fh):
            rows.append({**r, "speed_fps": int(r["speed_fps"]), "rate": float(r["rate"]),
                         "margin_ms": float(r["margin_ms"]),
                         "undelayed_peak_error_pct": float(r["undelayed_peak_error_pct"] or "nan"),
                         "undelayed_rms_error_rad": float(r["undelayed_rms_error_rad"] or "nan"),
                         "baseline_margin_ms": float(r["baseline_margin_ms"])})
    return rows, {}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="one directory for the CSV and figure")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--figure-only", action="store_true",
                    help="redraw the figure from the CSV (baselines from bench delay-margin)")
    args = ap.parse_args()
    csv_path = (args.out or ROOT / "data" / "investigation") / "laws_delay_margin.csv"
    png_path = (args.out or ROOT / "docs" / "figures") / "laws_delay_margin.png"
    if args.figure_only:
        from bench.studies.delay_margin import fly
        rows, _ = _read_csv(csv_path)
        baselines = {}
        for s in SPEEDS:
            zero = fly(f"flying_wing_{s}_baseline", {}, 0, 0.001)      # the margins' step
            baselines[s] = {"margin_ms": next(r["baseline_margin_ms"] for r in rows
                                              if r["speed_fps"] == s),
                            "undelayed_peak_error_pct": zero.peak_tracking_error_pct}
        for r in rows:
            r["baseline_undelayed_peak_error_pct"] = baselines[r["speed_fps"]]["undelayed_peak_error_pct"]
        _write_csv(csv_path, rows)
        figure(rows, baselines, png_path)
        print(f"written: {csv_path}, {png_path}")
        return 0
    jobs = [(law, speed, rate) for law in LAWS for speed in SPEEDS for rate in LAWS[law][2]]
    from bench.studies.delay_margin import delay_margins
    with ProcessPoolExecutor(args.workers) as pool:
        base_futures = {s: pool.submit(delay_margins, f"flying_wing_{s}_baseline", {},
                                       variants=("baseline",)) for s in SPEEDS}
        rows = []
        for row in pool.map(one_point, jobs):
            print(f"{row['law']:<18} {row['speed_fps']} ft/s rate {row['rate']:>8g}: margin "
                  f"{row['margin_ms']:6.1f} ms ({row['status']}), undelayed peak error "
                  f"{row['undelayed_peak_error_pct']:.1f} %", flush=True)
            rows.append(row)
        baselines = {}
        for s, f in base_futures.items():
            m = f.result()["variants"]["baseline"]
            zero = next((t for t in m["trials"] if t["delay_steps"] == 0), None)
            baselines[s] = {"margin_ms": 1e3 * m["margin_s"],
                            "undelayed_peak_error_pct": zero["peak_tracking_error_pct"] if zero
                            else float("nan")}
    for r in rows:
        r["baseline_margin_ms"] = baselines[r["speed_fps"]]["margin_ms"]
        r["baseline_undelayed_peak_error_pct"] = baselines[r["speed_fps"]]["undelayed_peak_error_pct"]
    _write_csv(csv_path, rows)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    figure(rows, baselines, png_path)
    print(f"written: {csv_path}, {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
