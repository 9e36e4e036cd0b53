#!/usr/bin/env python3
"""The Python module's costs, side by side in one process (docs/python.md, "Benchmark"):

- one batch call against a Python loop over single points, on the same points;
- against scipy.ndimage.distance_transform_edt on the same voxel grid: its build time and
  memory, and the lookup (numpy indexing) time, with how far its voxel-centre answers are from
  the exact distance.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py ../shared/maps/octomap/fr_078_tidyup.bt

Medians of 5 repetitions; the machine is shared, so read the ratios."""
import os
import statistics
import sys
import tempfile
import time

import numpy as np
import scipy.ndimage

import eodm


def median_seconds(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


if len(sys.argv) > 1:
    scan = sys.argv[1]
else:  # the shared maps' scan when they are beside the repository, else the bundled sample
    repo = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    scan = os.path.join(os.environ.get("EODM_SHARED_DIR") or os.path.join(repo, "..", "shared"),
                        "maps", "octomap", "fr_078_tidyup.bt")
    if not os.path.exists(scan):
        print(f"{os.path.normpath(scan)} is absent (the shared maps): measuring the bundled sample maps/samples/geb079.bt")
        scan = os.path.join(repo, "maps", "samples", "geb079.bt")
n = int(sys.argv[2]) if len(sys.argv) > 2 else 200000
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "scan.eodm")
    t = time.perf_counter()
    eodm.build(scan, path)
    build_s = time.perf_counter() - t
    m = eodm.Map.open(path)
    lo, hi = (np.array(v) for v in m.extent)
    vs = m.voxel_size
    rng = np.random.default_rng(1)
    pts = rng.uniform(lo, hi, (n, 3))
    print(f"map: {os.path.basename(scan)}, {m.nbytes / 2**20:.1f} MiB, built in {build_s:.1f} s; "
          f"{n} uniform points in its extent")

    rows = []  # (query, batch seconds per point, Python loop seconds per point)
    few = pts[:20000]
    for metric in ("l1", "euclidean"):
        batch = median_seconds(lambda: m.distance(pts, metric=metric)) / n
        loop = median_seconds(lambda: [m.distance(p, metric=metric) for p in few], repeat=3) / len(few)
        rows.append((f"distance, {metric}", batch, loop))
    for metric in ("l1", "euclidean"):
        batch = median_seconds(lambda: m.collides(pts, 0.1, metric=metric)) / n
        loop = median_seconds(lambda: [m.collides(p, 0.1, metric=metric) for p in few], repeat=3) / len(few)
        rows.append((f"collides r = 0.1 m, {metric}", batch, loop))

    # The dense grid scipy works on: one cell per voxel of the extent, black where the voxel's
    # centre is inside an obstacle (the obstacles are voxel boxes, so that is the voxel itself).
    dims = np.round((hi - lo) / vs).astype(int)
    axes = [lo[a] + (np.arange(dims[a]) + 0.5) * vs for a in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    occupied = (m.check(grid, 0.0) == eodm.COLLISION).reshape(dims)
    del grid
    t = time.perf_counter()
    edt = scipy.ndimage.distance_transform_edt(~occupied) * vs
    edt_s = time.perf_counter() - t
    index = np.minimum(((pts - lo) / vs).astype(int), dims - 1)
    lookup = median_seconds(lambda: edt[index[:, 0], index[:, 1], index[:, 2]])

    exact = m.distance(pts, metric="euclidean")
    approx = edt[index[:, 0], index[:, 1], index[:, 2]]
    err = np.abs(approx - exact)
    missed = np.mean((exact <= 0.1) & (approx > 0.1))

    print("\n| eodm query | one batch call, ns per point | a Python loop of single calls, ns per point | loop / batch |")
    print("|---|---:|---:|---:|")
    for name, batch, loop in rows:
        print(f"| {name} | {batch * 1e9:,.0f} | {loop * 1e9:,.0f} | {loop / batch:.1f}x |")
    print(f"\nscipy's grid, numpy lookup of the nearest voxel centre: {lookup / n * 1e9:,.0f} ns per point")
    print(f"\nscipy distance_transform_edt on {dims[0]} x {dims[1]} x {dims[2]} voxels: {edt_s:.2f} s, "
          f"{(edt.nbytes + occupied.nbytes) / 2**20:.0f} MiB (the distances and the occupancy), against the "
          f"{m.nbytes / 2**20:.1f} MiB map")
    print(f"its answers at the points: mean error {err.mean():.4f} m, max {err.max():.4f} m "
          f"(voxel {vs} m); it misses {missed * 100:.2f}% of the points within 0.1 m of an obstacle")
