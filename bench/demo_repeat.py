#!/usr/bin/env python3
"""The README's main job run again and again: `vine demo` (the multi-process system over LCM
in a private network namespace that vine demo makes; needs root) N times in a row, each in
its own output folder, and a table of the outcomes: reached or not, closest approach per
target, calibration, wall time. --hog K starts K busy-loop processes (one pinned to each CPU
in turn, bench/latency.py's) for the whole series: every core busy with another program.
Prints one JSON object (counts, closest approaches) and writes OUT/runs.csv.
Usage: bench/demo_repeat.py BUILD_DIR [--runs N] [--hog K] [--out DIR] [-- vine demo options...]
(docs/system.md, "The main job, repeated")"""
import csv
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from latency import start_hogs, stop_hogs  # noqa: E402


def option(name, default, kind=str):
    args = sys.argv[: sys.argv.index("--")] if "--" in sys.argv else sys.argv
    return kind(args[args.index(name) + 1]) if name in args else default


def run_once(vine, out_dir, extra):
    started = time.monotonic()
    process = subprocess.run([vine, "demo", "--out", out_dir] + extra, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    wall_s = time.monotonic() - started
    summary_path = os.path.join(out_dir, "summary.json")
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else {}
    targets = summary.get("targets", [])
    return {
        "exit": process.returncode,
        "reached": bool(targets) and all(t["reached"] for t in targets),
        "closest_m": [round(t["closest_approach_m"], 4) for t in targets],
        "calibration_ok": summary.get("calibration", {}).get("ok"),
        "calibration_status": summary.get("calibration", {}).get("status", ""),
        "wall_s": round(wall_s, 1),
        "stderr_tail": process.stderr.strip().splitlines()[-1:] if process.returncode else [],
    }


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(sys.argv) >= 2 else 2
    vine = os.path.join(os.path.abspath(sys.argv[1]), "bin", "vine")
    if not os.access(vine, os.X_OK):
        print(f"demo_repeat: {vine}: not an executable (BUILD_DIR?)", file=sys.stderr)
        return 2
    runs, hogs_wanted = option("--runs", 20, int), option("--hog", 0, int)
    out = os.path.abspath(option("--out", "out/demo_repeat"))
    extra = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    os.makedirs(out, exist_ok=True)
    hogs = start_hogs(hogs_wanted)
    rows = []
    try:
        for k in range(runs):
            row = run_once(vine, os.path.join(out, f"run{k + 1:02d}"), extra)
            rows.append(row)
            outcome = "reached" if row["reached"] else "MISSED" if row["closest_m"] else \
                f"NO RESULT (exit {row['exit']}: {' '.join(row['stderr_tail'])})"
            print(f"demo_repeat: run {k + 1}/{runs}: {outcome}, closest {row['closest_m']} m, "
                  f"calibration {row['calibration_status'][:60] or '-'}, {row['wall_s']} s", file=sys.stderr)
    finally:
        stop_hogs(hogs)
    with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ["exit"])
        writer.writeheader()
        writer.writerows(rows)
    closest = [c for r in rows for c in r["closest_m"]]
    print(json.dumps({"runs": len(rows), "reached": sum(r["reached"] for r in rows), "hogs": hogs_wanted,
                      "without_result": sum(not r["closest_m"] for r in rows),
                      "closest_m_max": max(closest) if closest else None,
                      "closest_m_median": sorted(closest)[len(closest) // 2] if closest else None,
                      "csv": os.path.join(out, "runs.csv")}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
