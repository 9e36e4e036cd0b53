#!/usr/bin/env python3
"""An atlas's tiles over its scan: `eodmc atlas build` cuts the bundled geb079 scan into tiles of
5.12 m with a halo of 1 m, and the picture shows a slice of the exact Euclidean distance with
each tile's square and the halo it was compiled with (docs/atlas.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/atlas_tiles.py [SCAN [PNG]]

The distances are the single map's: the atlas answers the same at every point (docs/atlas.md,
"Why the answers are exact")."""
import json
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches
import matplotlib.pyplot as plt
import numpy as np

import eodm

repo = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
eodmc = os.environ.get("EODMC") or os.path.join(repo, "build", "compiler", "eodmc")
scan = sys.argv[1] if len(sys.argv) > 1 else os.path.join(repo, "maps", "samples", "geb079.bt")
png = sys.argv[2] if len(sys.argv) > 2 else "atlas_tiles.png"
tile_size, halo = 5.12, 1.0

with tempfile.TemporaryDirectory() as tmp:
    atlas = os.path.join(tmp, "scan.atlas")
    subprocess.run([eodmc, "atlas", "build", scan, "-o", atlas, "--tile-size", str(tile_size), "--halo", str(halo),
                    "-q"], check=True)
    info = json.loads(subprocess.run([eodmc, "atlas", "info", atlas, "--json"], check=True, capture_output=True,
                                     text=True).stdout)
    single = os.path.join(tmp, "scan.eodm")
    eodm.build(scan, single)
    m = eodm.Map.open(single)

(lo, hi) = m.extent
z = lo[2] + 0.5 * (hi[2] - lo[2])
step = m.voxel_size / 2
xs = np.arange(lo[0], hi[0], step) + step / 2
ys = np.arange(lo[1], hi[1], step) + step / 2
gx, gy = np.meshgrid(xs, ys)
points = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)], axis=1)
d = m.distance(points, metric="euclidean").reshape(gx.shape)

fig, ax = plt.subplots(figsize=(10, 4.6))
image = ax.imshow(np.minimum(d, 1.5), origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="viridis")
ax.imshow(np.where(d == 0, 1.0, np.nan), origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="gray_r",
          vmin=0, vmax=1)
origin, voxel = info["origin"], info["voxelSize"]
edge = (1 << info["tileLevels"]) * voxel
halo_m = info["halo"] * voxel
for t in info["tiles"]:
    i, j = t["index"][0] + info["tileLo"][0], t["index"][1] + info["tileLo"][1]
    x0, y0 = origin[0] + i * edge, origin[1] + j * edge
    ax.add_patch(patches.Rectangle((x0, y0), edge, edge, fill=False, edgecolor="white", linewidth=1.2))
    ax.add_patch(patches.Rectangle((x0 - halo_m, y0 - halo_m), edge + 2 * halo_m, edge + 2 * halo_m, fill=False,
                                   edgecolor="white", linewidth=0.6, linestyle=":"))
ax.set_xlim(lo[0], hi[0])
ax.set_ylim(lo[1], hi[1])
fig.colorbar(image, ax=ax, label="Euclidean distance (m), capped at 1.5")
ax.set_title(f"{os.path.basename(scan)} as an atlas: {len(info['tiles'])} tiles of {edge:.2f} m (solid),\n"
             f"each compiled with a {halo_m:.2f} m halo (dotted); slice z = {z:.2f} m", fontsize=10)
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
fig.tight_layout()
fig.savefig(png, dpi=100)
print(f"{len(info['tiles'])} tiles of {edge:.2f} m with a {halo_m:.2f} m halo; wrote {png}")
