#!/usr/bin/env python3
"""A real OctoMap scan from Python: compile it in-process, plot a slice of its exact Euclidean
distance field with matplotlib, and check a batch of robot arm poses placed in it.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/scan_slice_and_arm.py [SCAN [PNG]]

Without SCAN it reads the shared maps' fr_078_tidyup.bt (../shared/maps/octomap/, beside the
repository, or under $EODM_SHARED_DIR) when they are there, else the bundled sample
maps/samples/geb079.bt, and says which. The arm is always the bundled spherized Panda
(maps/samples/vamp_panda_spherized.urdf). docs/python.md shows the picture and what the script
prints."""
import os
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import eodm

repo = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
samples = os.path.join(repo, "maps", "samples")
shared = os.environ.get("EODM_SHARED_DIR") or os.path.join(repo, "..", "shared")
if len(sys.argv) > 1:
    scan = sys.argv[1]
else:
    scan = os.path.join(shared, "maps", "octomap", "fr_078_tidyup.bt")
    if not os.path.exists(scan):
        print(f"{os.path.normpath(scan)} is absent (the shared maps): using the bundled sample maps/samples/geb079.bt")
        scan = os.path.join(samples, "geb079.bt")
png = sys.argv[2] if len(sys.argv) > 2 else "python_slice.png"
urdf = os.path.join(samples, "vamp_panda_spherized.urdf")

with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "scan.eodm")
    t = time.perf_counter()
    summary = eodm.build(scan, path)
    print(f"compiled {os.path.basename(scan)}: {summary['obstacle_boxes']} boxes, "
          f"{os.path.getsize(path) / 1e6:.1f} MB, {time.perf_counter() - t:.1f} s")
    m = eodm.Map.open(path)

    # A horizontal slice through the middle of the scan's extent, one sample per voxel.
    (lo, hi) = m.extent
    z = lo[2] + 0.5 * (hi[2] - lo[2])
    xs = np.arange(lo[0], hi[0], m.voxel_size) + m.voxel_size / 2
    ys = np.arange(lo[1], hi[1], m.voxel_size) + m.voxel_size / 2
    gx, gy = np.meshgrid(xs, ys)
    points = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)], axis=1)
    t = time.perf_counter()
    d = m.distance(points, metric="euclidean").reshape(gx.shape)
    print(f"slice z = {z:.2f} m: {points.shape[0]} exact Euclidean distances in "
          f"{(time.perf_counter() - t) * 1e3:.1f} ms")
    fig, ax = plt.subplots(figsize=(8, 6))
    image = ax.imshow(np.minimum(d, 2.0), origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="magma")
    ax.contour(gx, gy, d, levels=[0.05, 0.25, 0.5, 1.0], colors="white", linewidths=0.6)
    fig.colorbar(image, ax=ax, label="distance to the nearest obstacle (m), capped at 2")
    ax.set_title(f"{os.path.basename(scan)}: exact Euclidean distance at z = {z:.2f} m")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")

    # A batch of arm configurations, the base at a point of the slice half a metre from the
    # nearest obstacle (and a metre inside the extent at least), the robot in metres (map units are metres here).
    robot = eodm.Robot.from_urdf(urdf)
    inside = (gx > lo[0] + 1) & (gx < hi[0] - 1) & (gy > lo[1] + 1) & (gy < hi[1] - 1) & np.isfinite(d)
    iy, ix = np.unravel_index(np.argmin(np.where(inside, np.abs(d - 0.5), np.inf)), d.shape)
    base = np.array([xs[ix], ys[iy], z])
    rng = np.random.default_rng(1)
    q = rng.uniform(robot.lower_limits, robot.upper_limits, (10000, robot.dof))
    t = time.perf_counter()
    hit = robot.collides(m, q, base=base)
    took = time.perf_counter() - t
    print(f"{robot.name}: {len(q)} poses of {robot.sphere_count} spheres at base {np.round(base, 2)}: "
          f"{int(hit.sum())} collide or leave the map, {took / len(q) * 1e6:.1f} us per pose")
    first = robot.pose(q[np.argmax(hit)], base=base) if hit.any() else robot.pose(q[0], base=base)
    r = robot.check(m)
    if r.first_hit is not None:
        print(f"  e.g. pose {int(np.argmax(hit))}: sphere {r.first_hit} of radius {first.radii[r.first_hit]:.3f} m "
              f"at {np.round(first.centres[r.first_hit], 2)}, distance {r.distance[r.first_hit]:.3f} m")
