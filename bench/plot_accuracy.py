#!/usr/bin/python3
"""Turns the CSVs of bench_accuracy and the JSON of bench_solve_time into the PNGs of
docs/benchmarks/accuracy.md and docs/benchmarks/speed.md.

    /usr/bin/python3 bench/plot_accuracy.py [--csv docs/benchmarks/figures] [--solve-time solve_time.json]
                                            [--out docs/benchmarks/figures]

Debian's interpreter (/usr/bin/python3) has python3-matplotlib; a pyenv one may not.
--solve-time: Google Benchmark's JSON (--benchmark_out_format=json, with repetitions); its
medians are written to <out>/solve_time.csv. Without it, an existing <out>/solve_time.csv is
plotted.
"""
import argparse
import csv
import io
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

try:
    from PIL import Image
except ImportError:  # PNGs are then written as matplotlib makes them, only larger
    Image = None

# One style per method, the same in every figure.
STYLES = {
    "linear": dict(color="tab:blue", linestyle="-", marker="o"),
    "linear-always": dict(color="tab:blue", linestyle=":", marker="x"),
    "eyeloop": dict(color="black", linestyle="-", marker="s", linewidth=2),
    "opencv-tsai": dict(color="tab:orange", linestyle="--"),
    "opencv-park": dict(color="tab:green", linestyle="--"),
    "opencv-horaud": dict(color="tab:olive", linestyle="-."),
    "opencv-andreff": dict(color="tab:purple", linestyle="-."),
    "opencv-daniilidis": dict(color="tab:brown", linestyle=":"),
    "visp": dict(color="tab:red", linestyle="--", marker="^"),
    "oracle": dict(color="tab:gray", linestyle="-", linewidth=3, alpha=0.6),
    "oracle-isotropic": dict(color="tab:gray", linestyle="--", linewidth=2, alpha=0.6),
}


def style(method):
    return dict(STYLES.get(method, {}), markersize=4)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def value(text):
    return float("inf") if text in ("inf", "") else float(text)


def save(figure, path):
    """Saves a PNG and, with PIL, re-encodes it with a 64-colour palette: a few tens of kB."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=80)
    plt.close(figure)
    if Image is None:
        with open(path, "wb") as f:
            f.write(buffer.getvalue())
    else:
        buffer.seek(0)
        image = Image.open(buffer).convert("RGB").quantize(colors=64)
        image.save(path, optimize=True)
    print("wrote", path, os.path.getsize(path), "bytes")


def finite(xs, ys):
    pairs = [(x, y) for x, y in zip(xs, ys) if math.isfinite(y) and y > 0]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def plot_seed(rows, title, xlabel, path):
    """RR-3507's Figures 3.2, 3.4, 3.5: RMS rotation and translation errors, plus the share of
    trials answered (our methods decline when the data do not determine the transform)."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for method in methods:
        mine = [r for r in rows if r["method"] == method]
        x = [value(r["x"]) for r in mine]
        answered = [1.0 - int(r["translation_failures"]) / int(r["trials"]) for r in mine]
        for axis, column in ((axes[0], "rms_quaternion_error"), (axes[1], "rms_translation_relative")):
            xs, ys = finite(x, [value(r[column]) for r in mine])
            if xs:
                axis.plot(xs, ys, label=method, **style(method))
        axes[2].plot(x, answered, label=method, **style(method))
    axes[0].set_ylabel("RMS ||q_est - q||")
    axes[1].set_ylabel("RMS ||t - t*|| / ||t*||")
    axes[2].set_ylabel("share of trials with a full answer")
    axes[2].set_ylim(-0.05, 1.05)
    for axis in axes[:2]:
        axis.set_ylim(bottom=0.0)
    for axis in axes:
        axis.set_xlabel(xlabel)
        axis.grid(True, which="both", alpha=0.3)
    axes[2].legend(fontsize=7, loc="lower left")
    figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    save(figure, path)


def plot_seed_time(large_rows, count_rows, path):
    """RR-3507's Figures 3.3 and 3.6: mean computation time."""
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for axis, rows, xlabel in ((axes[0], large_rows, "noise (2 large motions)"),
                               (axes[1], count_rows, "number of small pure rotations (noise 0.01)")):
        for method in dict.fromkeys(r["method"] for r in rows):
            mine = [r for r in rows if r["method"] == method]
            axis.plot([value(r["x"]) for r in mine], [value(r["mean_time_us"]) for r in mine],
                      label=method, **style(method))
        axis.set_yscale("log")
        axis.set_xlabel(xlabel)
        axis.set_ylabel("mean time per calibration (us)")
        axis.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=7, ncol=2)
    figure.suptitle("Mean solve time in RR-3507's simulations (one shared core; wall clock)",
                    fontsize=10)
    figure.tight_layout()
    save(figure, path)


def plot_station_count(rows, path):
    methods = [m for m in dict.fromkeys(r["method"] for r in rows) if m != "oracle-from-ours"]
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for method in methods:
        mine = [r for r in rows if r["method"] == method]
        n = [int(r["stations"]) for r in mine]
        for axis, column in ((axes[0], "median_rotation_deg"), (axes[1], "median_translation_mm")):
            xs, ys = finite(n, [value(r[column]) for r in mine])
            axis.plot(xs, ys, label=method, **style(method))
    axes[0].set_ylabel("median rotation error (deg)")
    axes[1].set_ylabel("median translation error (mm)")
    for axis in axes:
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel("stations N (large motions, realistic noise)")
        axis.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=7, ncol=2)
    figure.tight_layout()
    save(figure, path)


def plot_targets(rows, path):
    """Ours and the best peer, each over the known-noise ML estimate, per scenario."""
    rows = [r for r in rows if r["measure"] in ("rotation", "translation")
            and "true scale" not in r["scenario"]]
    labels = []
    for r in rows:
        label = "%s N=%s" % (r["scenario"], r["stations"])
        if label not in labels:
            labels.append(label)
    figure, axes = plt.subplots(2, 1, figsize=(12, 6.5), sharex=True)
    width = 0.38
    for axis, measure in zip(axes, ("rotation", "translation")):
        mine = {("%s N=%s" % (r["scenario"], r["stations"])): r for r in rows if r["measure"] == measure}
        ours = [value(mine[l]["ours"]) / value(mine[l]["oracle"]) for l in labels]
        peers = [value(mine[l]["best_peer"]) / value(mine[l]["oracle"]) for l in labels]
        factors = [value(mine[l]["oracle_factor"]) for l in labels]
        x = range(len(labels))
        top = 2.0
        low = [value(mine[l]["ours_over_oracle_low"]) for l in labels]
        high = [value(mine[l]["ours_over_oracle_high"]) for l in labels]
        axis.bar([i - width / 2 for i in x], [min(o, top) for o in ours], width,
                 label="eyeloop / oracle (95% bootstrap interval)", color="black",
                 yerr=[[max(0.0, o - lo) for o, lo in zip(ours, low)],
                       [max(0.0, min(hi, top) - o) for o, hi in zip(ours, high)]],
                 error_kw=dict(ecolor="tab:gray", capsize=2, linewidth=1))
        axis.bar([i + width / 2 for i in x], [min(p, top) for p in peers], width,
                 label="best peer / oracle", color="tab:orange")
        for i, (o, p) in enumerate(zip(ours, peers)):
            for offset, ratio in ((-width / 2, o), (width / 2, p)):
                if ratio > top:  # clipped: say by how much
                    axis.text(i + offset, top * 0.97, "%.0fx" % ratio, ha="center", va="top",
                              fontsize=6, rotation=90, color="white")
        axis.step([i - 0.5 for i in x] + [len(labels) - 0.5], factors + factors[-1:], where="post",
                  color="tab:red", linestyle="--", label="target (x1.1, x1.5 with outliers)")
        axis.axhline(1.0, color="gray", linewidth=0.8)
        axis.set_ylim(0.0, top)
        axis.set_ylabel("median %s error\nover the oracle's (clipped at 2)" % measure)
        axis.grid(True, which="both", axis="y", alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left")
    axes[1].set_xticks(list(range(len(labels))))
    axes[1].set_xticklabels(labels, rotation=40, ha="right", fontsize=7)
    figure.tight_layout()
    save(figure, path)


def solve_time_rows_from_json(path):
    with open(path) as f:
        report = json.load(f)
    rows = []
    for b in report["benchmarks"]:
        if b.get("run_type") != "aggregate" or b.get("aggregate_name") != "median":
            continue
        match = re.match(r"solve/([^/]+)/(\d+)", b["run_name"])
        if not match:
            continue
        scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b.get("time_unit", "ns")]
        rows.append(dict(method=match.group(1), stations=int(match.group(2)),
                         median_cpu_us="%.6g" % (b["cpu_time"] * scale),
                         median_wall_us="%.6g" % (b["real_time"] * scale),
                         repetitions=b.get("repetitions", "")))
    context = report.get("context", {})
    return rows, context


def plot_solve_time(rows, path):
    figure, axis = plt.subplots(figsize=(7, 4.5))
    for method in dict.fromkeys(r["method"] for r in rows):
        mine = sorted((r for r in rows if r["method"] == method), key=lambda r: int(r["stations"]))
        axis.plot([int(r["stations"]) for r in mine], [value(r["median_cpu_us"]) for r in mine],
                  label=method, **style(method))
    n = [3, 1000]
    axis.plot(n, [0.5 * x for x in n], color="gray", linewidth=0.8, linestyle=":", label="slope 1")
    axis.plot(n, [5.0 * x * x for x in n], color="gray", linewidth=0.8, linestyle="--",
              label="slope 2")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_ylim(1, 5e6)
    axis.set_xlabel("stations N")
    axis.set_ylabel("median CPU time per solve (us)")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend(fontsize=7, ncol=2)
    figure.tight_layout()
    save(figure, path)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--csv", default="docs/benchmarks/figures", help="folder of bench_accuracy's CSVs")
    parser.add_argument("--solve-time", help="bench_solve_time's JSON output")
    parser.add_argument("--out", default="docs/benchmarks/figures", help="folder for the PNGs")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    def csv_path(name):
        return os.path.join(args.csv, name + ".csv")

    if os.path.exists(csv_path("seed_noise_large_motions")):
        large = read_csv(csv_path("seed_noise_large_motions"))
        small = read_csv(csv_path("seed_noise_small_motions"))
        count = read_csv(csv_path("seed_small_pure_rotations"))
        plot_seed(large, "RR-3507 Fig. 3.2 redone: 2 general (large) motions, errors against noise",
                  "noise", os.path.join(args.out, "seed_noise_large_motions.png"))
        plot_seed(small, "RR-3507 Fig. 3.4 redone: 2 small motions, errors against noise", "noise",
                  os.path.join(args.out, "seed_noise_small_motions.png"))
        plot_seed(count, "RR-3507 Fig. 3.5 redone: small pure robot rotations, noise 0.01",
                  "number of motions", os.path.join(args.out, "seed_small_pure_rotations.png"))
        plot_seed_time(large, count, os.path.join(args.out, "seed_time.png"))
    if os.path.exists(csv_path("realistic_station_count")):
        plot_station_count(read_csv(csv_path("realistic_station_count")),
                           os.path.join(args.out, "realistic_station_count.png"))
    if os.path.exists(csv_path("targets")):
        plot_targets(read_csv(csv_path("targets")), os.path.join(args.out, "realistic_targets.png"))

    solve_csv = os.path.join(args.out, "solve_time.csv")
    if args.solve_time:
        rows, context = solve_time_rows_from_json(args.solve_time)
        with open(solve_csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=["method", "stations", "median_cpu_us",
                                                   "median_wall_us", "repetitions"])
            writer.writeheader()
            writer.writerows(rows)
        print("wrote", solve_csv, "(load average at start: %s)" % context.get("load_avg"))
    if os.path.exists(solve_csv):
        plot_solve_time(read_csv(solve_csv), os.path.join(args.out, "solve_time.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
