#!/usr/bin/env python3
"""Summarizes bench_online_knocks' CSV rows (one file or several shards) against the targets of
docs/benchmarks/online_recalibration.md:

    python3 bench/summarize_online_knocks.py SHARD.csv [SHARD.csv ...]

Knock cases whose knock never happened (the mission ended before it) are left out.
"""
import csv
import statistics
import sys


def percentile(values, fraction):
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * (len(ordered) - 1)))]


def main(paths):
    rows = []
    for path in paths:
        with open(path, newline="") as file:
            rows.extend(csv.DictReader(file))
    knocks = [r for r in rows if r["kind"] == "knock" and r["knocked"] == "1"]
    free = [r for r in rows if r["kind"] == "free"]
    print(f"{len(knocks)} knock cases, {len(free)} knock-free missions")
    for size in sorted({(r["knock_deg"], r["knock_mm"]) for r in knocks}, key=lambda s: float(s[0])):
        cases = [r for r in knocks if (r["knock_deg"], r["knock_mm"]) == size]
        detected = [r for r in cases if r["detected"] == "1"]
        latencies = [float(r["latency_s"]) for r in detected]
        within = [r for r in cases if r["within_target"] == "1"]

        def ratio(r):
            batch_deg, batch_mm = float(r["batch_rotation_deg"]), float(r["batch_translation_mm"])
            if batch_deg <= 0.0 or batch_mm <= 0.0:
                return float("inf")
            return max(float(r["final_rotation_deg"]) / batch_deg,
                       float(r["final_translation_mm"]) / batch_mm)

        ratios = [ratio(r) for r in cases]
        within_2x = [r for r, q in zip(cases, ratios) if r["within_target"] == "1" and q <= 2.0]
        false_alarms = sum(int(r["false_alarms"]) for r in cases)
        print(f"knock {size[0]} deg / {size[1]} mm: {len(cases)} cases; detected "
              f"{len(detected)} ({100.0 * len(detected) / len(cases):.0f} %); latency median "
              f"{percentile(latencies, 0.5):.3f} s, p95 {percentile(latencies, 0.95):.3f} s, max "
              f"{max(latencies, default=float('nan')):.3f} s; within 0.1 deg / 1 mm "
              f"{len(within)} ({100.0 * len(within) / len(cases):.0f} %); also within 2x batch ML "
              f"{len(within_2x)} ({100.0 * len(within_2x) / len(cases):.0f} %); ratio to batch "
              f"median {percentile(ratios, 0.5):.1f}; false alarms {false_alarms}")
        worst = sorted(cases, key=lambda r: -float(r["final_rotation_deg"]))[:3]
        for r in worst:
            print(f"    worst: seed {r['seed']} at {r['knock_time_s']} s: "
                  f"{float(r['final_rotation_deg']):.3f} deg {float(r['final_translation_mm']):.2f} mm,"
                  f" {r['false_alarms']} false alarms")
    if free:
        alarms = sum(int(r["false_alarms"]) for r in free)
        within = sum(r["within_target"] == "1" for r in free)
        print(f"knock-free: {alarms} false alarms in {len(free)} missions "
              f"({sum(int(r['false_alarms']) > 0 for r in free)} missions with one); final eMc "
              f"within 0.1 deg / 1 mm in {within}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
