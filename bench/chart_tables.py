#!/usr/bin/env python3
"""Markdown tables of one speed_accuracy CSV, as bench/SPEED_ACCURACY.md shows them.

usage: bench/chart_tables.py bench/charts/NAME.csv [--reference-spp N]

Prints the per-point table (method, budget, wall and pass-1 seconds, particles, spp, relative
MSE, RMSE, mean relative bias; means over the seeds of a --seeds run, relative MSE with its
standard error) and the equal-time ratios path / final and path / guided: at equal budget (with
the ratio's standard error from the two points' where there are several seeds), and at equal wall time, where path's curve is interpolated log-log at the
method's measured wall time (beyond its last point path's error is scaled as 1 / t).

With --reference-spp N (the reference was rendered by the path tracer at N spp, as
speed_accuracy's cached references are), it also estimates the reference's own noise and the
equal-budget ratios without it. Against a reference r with noise of its own, a method's
measured relative MSE is its error against the truth plus R, the reference's variance part;
for the path tracer at n spp that sum is V (1/n + 1/N), so each path point gives
R = measured n / (N + n). R is the mean of those, and the ratios become
(path - R) / (method - R): what the chart would show against an exact reference.
"""
import csv
import math
import sys


def particles(value):
    n = int(value)
    return "-" if n == 0 else f"{n / 1e6:.2f}M"


def number(x):
    return f"{x:.3g}"


def stderr_of(row):
    """The standard error of a point's mean relative MSE (0: one seed, or an older CSV)."""
    return float(row.get("rel_mse_stderr") or 0)


def mse_cell(row):
    se = stderr_of(row)
    return number(float(row["rel_mse"])) + (f" ± {se:.2g}" if se > 0 else "")


def ratio_cell(path_row, row):
    """path / method at equal budget, with the ratio's standard error where both have one."""
    p, m = float(path_row["rel_mse"]), float(row["rel_mse"])
    ratio = p / m
    sp, sm = stderr_of(path_row), stderr_of(row)
    if sp > 0 and sm > 0:
        return f"{ratio:.2f}x ± {ratio * math.hypot(sp / p, sm / m):.2f}"
    return f"{ratio:.2f}x"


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


def reference_noise(path, reference_spp):
    """The reference's variance part of relative MSE, from path's points."""
    estimates = [float(r["rel_mse"]) * int(r["spp"]) / (reference_spp + int(r["spp"])) for r in path.values()]
    return sum(estimates) / len(estimates)


def reference_noise_table(rows, path, methods, reference_spp):
    """The reference's own noise, estimated from path's points, and the ratios without it."""
    noise = reference_noise(path, reference_spp)
    print()
    print(f"Reference noise (its variance part of relative MSE, from path's points at {reference_spp} spp): "
          f"{noise:.3g}")
    print()
    print("| budget s |" + "".join(f" path / {m}, reference noise taken out |" for m in methods))
    print("|---:|" + "---:|" * len(methods))
    for budget in sorted(path):
        cells = []
        for m in methods:
            point = next((r for r in rows if r["method"] == m and float(r["budget_s"]) == budget), None)
            excess = float(point["rel_mse"]) - noise if point else 0
            if point is None:
                cells.append("-")
            elif excess <= 0:
                cells.append("(within the reference's noise)")
            else:
                cells.append(f"{(float(path[budget]['rel_mse']) - noise) / excess:.2f}x")
        print(f"| {budget:g} | " + " | ".join(cells) + " |")


def baseline_table(rows, noise=0.0):
    """Baseline / final relative MSE at equal budget, and the biases (issue 27's target); with the
    reference's noise `noise` taken out of both where it is given."""
    baselines = [m for m in ("radiosity", "photonmap") if any(r["method"] == m for r in rows)]
    final = {float(r["budget_s"]): r for r in rows if r["method"] == "final"}
    if not baselines or not final:
        return
    print()
    what = ", reference noise taken out" if noise > 0 else ""
    print("| budget s |" + "".join(f" {m} / final, rel. MSE{what} |" for m in baselines) + " final bias |" +
          "".join(f" {m} bias |" for m in baselines))
    print("|---:|" + "---:|" * (2 * len(baselines) + 1))
    for budget in sorted(final):
        ratios, biases = [], []
        for m in baselines:
            point = next((r for r in rows if r["method"] == m and float(r["budget_s"]) == budget), None)
            excess = float(final[budget]["rel_mse"]) - noise
            if point is None:
                ratios.append("-")
            elif excess <= 0:
                ratios.append("(final within the reference's noise)")
            else:
                ratios.append(f"{(float(point['rel_mse']) - noise) / excess:.1f}x")
            biases.append(f"{100 * float(point['mean_rel_bias']):+.2f}%" if point else "-")
        final_bias = f"{100 * float(final[budget]['mean_rel_bias']):+.2f}%"
        print(f"| {budget:g} | " + " | ".join(ratios) + f" | {final_bias} | " + " | ".join(biases) + " |")


def main():
    args = sys.argv[1:]
    reference_spp = 0
    if "--reference-spp" in args:
        i = args.index("--reference-spp")
        if i + 1 >= len(args) or not args[i + 1].isdigit() or int(args[i + 1]) <= 0:
            sys.exit("chart_tables: --reference-spp needs a positive whole number")
        reference_spp = int(args[i + 1])
        del args[i : i + 2]
    if len(args) != 1:
        sys.exit(__doc__)
    with open(args[0], newline="") as f:
        rows = list(csv.DictReader(f))
    print("| method | budget s | wall s | pass 1 s | pass-1 particles | spp | rel. MSE | RMSE | mean rel. bias |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['method']} | {float(r['budget_s']):g} | {float(r['wall_s']):.2f} | {float(r['pass1_s']):.2f} | "
              f"{particles(r['pass1_particles'])} | {r['spp']} | {mse_cell(r)} | "
              f"{number(float(r['rmse']))} | {100 * float(r['mean_rel_bias']):+.2f}% |")
    baseline_table(rows)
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
            cells.append(ratio_cell(path[budget], point))
            cells.append(f"{path_error_at(path_points, float(point['wall_s'])) / error:.2f}x")
        print(f"| {budget:g} | " + " | ".join(cells) + " |")
    if reference_spp:
        reference_noise_table(rows, path, methods, reference_spp)
        baseline_table(rows, reference_noise(path, reference_spp))


if __name__ == "__main__":
    main()
