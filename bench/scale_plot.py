#!/usr/bin/python3
"""The scale benchmark's log-log plot (bench/scale_big.sh): cost (fit +
projection + reconstruction of the 10,799 held-out poses, seconds) against
the training poses N, one line per method and side (mocaprender solid,
scikit-learn dashed), from out/bench-scale/results.tsv; prints each C
method's slope between 16k and the largest N. matplotlib, Agg backend.

    /usr/bin/python3 bench/scale_plot.py RESULTS.tsv OUT.png
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
    series = {}
    for r in rows:
        if r["cost_s"] in ("-", "") or r["n"] in ("-", "") or r["note"]:
            continue
        series.setdefault((r["side"], r["method"]), []).append((int(r["n"]), float(r["cost_s"])))
    fig, ax = plt.subplots(figsize=(7, 5), dpi=110)
    colours = {"pca": "tab:blue", "kpca": "tab:orange", "isomap": "tab:green"}
    names = {"pca": "PCA", "kpca": "kernel PCA (landmarks 2,000)", "isomap": "Isomap (landmarks)"}
    for (side, meth), pts in sorted(series.items()):
        pts.sort()
        xs, ys = zip(*pts)
        lab = names[meth] if side == "C" else "scikit-learn " + meth
        ax.plot(xs, ys, "-o" if side == "C" else "--s", color=colours[meth], label=lab,
                alpha=1.0 if side == "C" else 0.7)
        if side == "C" and len(pts) >= 2:
            lo = [p for p in pts if p[0] >= 16000]
            if len(lo) >= 2 and lo[0][1] > 0:
                (n0, c0), (n1, c1) = lo[0], lo[-1]
                print(f"slope {meth}: {math.log(c1 / c0) / math.log(n1 / n0):.2f} "
                      f"between N = {n0} and {n1} (target <= 1.2)")
    xs = [1e3, 1e6]
    ax.plot(xs, [1e-3 * x / 1e3 for x in xs], ":", color="grey", label="slope 1 (for reference)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(3000, 400000)
    ax.set_xlabel("training poses N (120 fps, d = 60)")
    ax.set_ylabel("fit + reconstruct 10,799 held-out poses (s)")
    ax.set_title("Scale: cost against N, r = 10")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main())
