#!/usr/bin/python3
"""Plots of the thesis chapter 4 rerun from eodm_thesis_bench's CSV files.

    /usr/bin/python3 bench/plots.py RESULTS_DIR OUT_DIR

Writes into OUT_DIR (PNG, matplotlib's Agg backend; Debian's python3-matplotlib):
  thesis-tradeoff-2d.png, thesis-tradeoff-3d.png   memory against query time per environment,
                                                   thesis Figures 4.2 and 4.4 (the thesis' four)
  thesis-peers-3d.png                              the same in 3D with today's peers (OctoMap,
                                                   FCL, DynamicEDT3D), when the harness ran them
  thesis-locations-3d.png, thesis-locations-2d.png single locations on the chessboard, each
                                                   queried 100 times over, thesis Figure 4.3
  thesis-scale-size.png                            memory and build time against world size
  thesis-scale-surface.png                         memory and build time against obstacle surface
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The thesis' markers (Figure 4.3): DM circles, octree rhomboids, ODM squares, EODM triangles.
STYLE = {
    "DM": dict(marker="o", color="tab:gray"),
    "Octree": dict(marker="D", color="tab:blue"),
    "ODM": dict(marker="s", color="tab:green"),
    "EODM": dict(marker="^", color="tab:red"),
    # Today's peers (bench/peer_methods.hpp).
    "OctoMap search": dict(marker="v", color="tab:purple"),
    "OctoMap bbx": dict(marker="P", color="tab:purple"),
    "FCL": dict(marker="X", color="tab:orange"),
    "DynamicEDT3D": dict(marker="*", color="tab:brown"),
}
THESIS_METHODS = ("DM", "Octree", "ODM", "EODM")


def style(method):
    return STYLE.get(method, dict(marker="x", color="black"))


def read(results, name):
    with open(os.path.join(results, name), newline="") as f:
        return list(csv.DictReader(f))


def methods_in(rows):
    seen = []
    for r in rows:
        if r["method"] not in seen:
            seen.append(r["method"])
    return seen


def tradeoff(results, out, dim, filename, title, with_peers):
    envs = [r for r in read(results, "environments.csv") if r["dimension"] == str(dim)]
    if not envs:
        return
    memory = {(r["environment"], r["method"]): int(r["bytes"]) for r in read(results, "methods.csv")}
    queries = [r for r in read(results, "queries.csv")
               if r["points"] == "uniform" and (with_peers or r["method"] in THESIS_METHODS)]
    fig, axes = plt.subplots(1, len(envs), figsize=(3.2 * len(envs), 3.4), sharey=True, squeeze=False)
    axes = axes[0]
    for ax, env in zip(axes, envs):
        name = env["environment"]
        for q in (q for q in queries if q["environment"] == name):
            m = q["method"]
            x = memory[(name, m)]
            s = style(m)
            ax.plot([x], [float(q["latency_ns"])], linestyle="none", markersize=8, label=m, **s)
            ax.plot([x], [float(q["throughput_ns"])], linestyle="none", markersize=8, fillstyle="none", **s)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("memory (bytes)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("ns per query (filled: latency, hollow: throughput)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center right", fontsize=8)  # beside the panels, clear of the points
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 0.86 if with_peers else 0.9, 1))
    fig.savefig(os.path.join(out, filename), dpi=110)
    plt.close(fig)


def locations(results, out, dim):
    env = f"{dim}d-5-chessboard"
    rows = [r for r in read(results, "locations.csv") if r["environment"] == env and r["method"] in THESIS_METHODS]
    if not rows:
        return
    fig, ax = plt.subplots(figsize=(9, 3.6))
    for m in methods_in(rows):
        pts = [(int(r["location"]), float(r["ns"])) for r in rows if r["method"] == m]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], linestyle="none", markersize=5, fillstyle="none",
                label=m, **style(m))
    ax.set_yscale("log")
    ax.set_xlabel("robot location (100 random locations, each queried 100 times over)")
    ax.set_ylabel("ns per query")
    ax.set_title(f"{env}: time of single sphere tests (thesis Figure 4.3)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=4)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"thesis-locations-{dim}d.png"), dpi=110)
    plt.close(fig)


def scale(results, out, xkey, xlabel, filename, title):
    rows = read(results, "scale.csv")
    fig, (mem, build) = plt.subplots(1, 2, figsize=(11, 4.2))
    for m in methods_in(rows):
        s = style(m)
        density = [r for r in rows if r["method"] == m and r["series"] == "density"]
        for series, line in (("density", "-"), ("fixed", "--")):
            pts = [r for r in rows if r["method"] == m and r["series"] == series]
            if not pts:
                continue
            if series == "fixed" and density:
                pts = [max(density, key=lambda r: int(r["size"]))] + pts  # it starts from density's 1024^3
            label = f"{m} ({series})"
            mem.plot([float(r[xkey]) for r in pts], [float(r["bytes"]) for r in pts], linestyle=line, label=label,
                     fillstyle="full" if all(r["built"] == "1" for r in pts) else "none", **s)
            built = [r for r in pts if r["built"] == "1"]
            if built:
                build.plot([float(r[xkey]) for r in built], [float(r["build_s"]) for r in built], linestyle=line,
                           label=label, **s)
    for ax, ylabel in ((mem, "memory (bytes)"), (build, "creation time (s)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    mem.set_title("memory (hollow: DM size stated, not built)", fontsize=9)
    build.set_title("creation time from the octree", fontsize=9)
    build.legend(fontsize=7, ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, filename), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    results, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    for dim in (2, 3):
        tradeoff(results, out, dim, f"thesis-tradeoff-{dim}d.png",
                 f"{dim}D, 256^{dim}: memory against query time, r in [1, 2] (thesis Figure {'4.2' if dim == 2 else '4.4'})",
                 with_peers=False)
        locations(results, out, dim)
    if any(r["method"] not in THESIS_METHODS for r in read(results, "methods.csv")):
        tradeoff(results, out, 3, "thesis-peers-3d.png",
                 "3D, 256^3: memory against query time with today's peers (Euclidean; the point search r = 0)",
                 with_peers=True)
    if os.path.exists(os.path.join(results, "scale.csv")):
        scale(results, out, "size", "world size (voxels per axis)", "thesis-scale-size.png",
              "3D scale series: density constant up to 1024^3 (solid), then a fixed obstacle set (dashed)")
        scale(results, out, "surface", "obstacle surface (voxel faces)", "thesis-scale-surface.png",
              "3D scale series against the obstacle surface")


if __name__ == "__main__":
    main()
