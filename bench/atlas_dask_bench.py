"""The same planned atlas build three ways, side by side in rounds (docs/atlas.md, "Dask"):
`eodmc atlas build --jobs W` in one process; `eodmc atlas plan`, W build-tile processes at a time
(xargs -P W, as GNU parallel would) and `commit`; eodm.atlas.build on a LocalCluster of W workers
it makes and closes (its start and close included). Checks that all three write the same files,
and prints each one's median wall time.

    PYTHONPATH=build/python /usr/bin/python3 bench/atlas_dask_bench.py [CLOUD.pcd] \\
        [--eodmc build/compiler/eodmc] [--workers 2] [--rounds 3] [--tile-size 25.6] [--halo 0.5] [--resolution 0.1]

Without CLOUD it reads the shared FAST-LIO map (../shared/maps/pointclouds/), and says so if absent.
"""
import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import eodm

ROOT = Path(__file__).resolve().parents[1]


def files_of(directory):
    return {str(p.relative_to(directory)): p.read_bytes() for p in sorted(Path(directory).rglob("*")) if p.is_file()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cloud", nargs="?", default=str(ROOT / ".." / "shared" / "maps" / "pointclouds" /
                                                   "fastlio_mid360_scans.pcd"))
    ap.add_argument("--eodmc", default=str(ROOT / "build" / "compiler" / "eodmc"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--tile-size", type=float, default=25.6)
    ap.add_argument("--halo", type=float, default=0.5)
    ap.add_argument("--resolution", type=float, default=0.1)
    a = ap.parse_args()
    if not Path(a.cloud).exists():
        sys.exit(f"{a.cloud} is absent (the shared maps, ../shared/maps/pointclouds/); name a cloud")
    e, w = a.eodmc, a.workers
    flags = ["--tile-size", repr(a.tile_size), "--halo", repr(a.halo), "--resolution", repr(a.resolution)]
    work = Path(tempfile.mkdtemp(prefix="atlas-dask-bench."))
    out, plan = work / "a.atlas", work / "plan"

    def eodmc_build():
        subprocess.run([e, "atlas", "build", a.cloud, "-o", str(out), *flags, "--jobs", str(w), "-q"], check=True)

    def xargs_build():
        subprocess.run([e, "atlas", "plan", a.cloud, "-o", str(plan), *flags, "-q"], check=True)
        n = eodm.atlas.plan_tile_count(plan)
        subprocess.run(["xargs", "-P", str(w), "-I{}", e, "atlas", "build-tile", str(plan), "{}", "-q"],
                       input="".join(f"{i}\n" for i in range(n)), text=True, check=True)
        subprocess.run([e, "atlas", "commit", str(plan), str(out), "-q"], check=True)

    def dask_build():
        eodm.atlas.build(a.cloud, out, n_workers=w, eodmc=e, tile_size=a.tile_size, halo=a.halo,
                         resolution=a.resolution)

    ways = {"eodmc atlas build --jobs %d" % w: eodmc_build, "plan, xargs -P %d build-tile, commit" % w: xargs_build,
            "eodm.atlas.build, LocalCluster of %d" % w: dask_build}
    times, files = {k: [] for k in ways}, {}
    try:
        for _ in range(a.rounds):
            for name, way in ways.items():
                shutil.rmtree(out, ignore_errors=True)
                shutil.rmtree(plan, ignore_errors=True)
                t = time.perf_counter()
                way()
                times[name].append(time.perf_counter() - t)
                files[name] = files_of(out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    same = all(f == next(iter(files.values())) for f in files.values())
    tiles = sum(k.startswith("tiles/") for k in next(iter(files.values())))
    print(f"{Path(a.cloud).name}: {' '.join(flags)}, {tiles} tile files; the three write the same files: {same}")
    for name, ts in times.items():
        print(f"  {name:40s} median {statistics.median(ts):5.1f} s   ({', '.join('%.1f' % t for t in ts)})")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
