#!/usr/bin/env python3
"""Markdown tables of one speed_accuracy CSV, as bench/SPEED_ACCURACY.md shows them.

usage: bench/chart_tables.py bench/charts/NAME.csv

Prints the per-point table (method, budget, wall and pass-1 seconds, particles, spp, relative
MSE, RMSE, mean relative bias) and the equal-time ratios path / final and path / guided: at
equal budget, and at equal wall time, where path's curve is interpolated log-log at the
method's measured wall time (beyond its last point path's error is scaled as 1 / t).
"""
import csv
import math
import sys


def particles(value):
    n = int(value)
    return "-" if n == 0 else f"{n / 1e6:.2f}M"


def number(x):
    return f"{x:.3g}"


def path_error_at(path_points, wall):
    """Path's relative MSE at `wall` seconds, log-log between its points."""
    points = sorted(path_points)
    if wall <= points[0][0]:
        (t0, e0), (t1, e1) = points[0], points[1]
    elif wall >= points[-1][0]:
        t, e = points[-1]
        return e * t / wall
    else:
        i = max(k for k in range(len(points)) if points[k][0] <= wall)
        (t0, e0), (t1, e1) = points[i], points[i + 1]
    slope = (math.log(e1) - math.log(e0)) / (math.log(t1) - math.log(t0))
    return math.exp(math.log(e0) + slope * (math.log(wall) - math.log(t0)))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    print("| method | budget s | wall s | pass 1 s | pass-1 particles | spp | rel. MSE | RMSE | mean rel. bias |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['method']} | {float(r['budget_s']):g} | {float(r['wall_s']):.2f} | {float(r['pass1_s']):.2f} | "
              f"{particles(r['pass1_particles'])} | {r['spp']} | {number(float(r['rel_mse']))} | "
              f"{number(float(r['rmse']))} | {100 * float(r['mean_rel_bias']):+.2f}% |")
    path = {float(r["budget_s"]): r for r in rows if r["method"] == "path"}
    path_points = [(float(r["wall_s"]), float(r["rel_mse"])) for r in path.values()]
    methods = [m for m in ("final", "guided") if any(r["method"] == m for r in rows)]
    if not path or not methods:
        return
    print()
    header = "| budget s |" + "".join(f" path / {m}, equal budget | path / {m}, equal wall time |" for m in methods)
    print(header)
    print("|---:|" + "---:|---:|" * len(methods))
    for budget in sorted(path):
        cells = []
        for m in methods:
            point = next((r for r in rows if r["method"] == m and float(r["budget_s"]) == budget), None)
            if point is None:
                cells += ["-", "-"]
                continue
            error = float(point["rel_mse"])
            cells.append(f"{float(path[budget]['rel_mse']) / error:.2f}x")
            cells.append(f"{path_error_at(path_points, float(point['wall_s'])) / error:.2f}x")
        print(f"| {budget:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
