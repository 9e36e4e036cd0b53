"""Two workers against one on one cloud (docs/atlas.md, "A synthetic city"), side by side:
eodm.atlas.build on a LocalCluster of W workers (the whole call: plan, tiles as tasks, commit);
the plan's tiles by `xargs -P W eodmc atlas build-tile --threads 1` (the plan made once, apart); and a pure
CPU loop in W processes, for what the machine's cores themselves give.

    PYTHONPATH=build/python /usr/bin/python3 bench/atlas_dask_speedup.py CLOUD.pcd \\
        [--eodmc build/compiler/eodmc] [--tile-size 25.6] [--halo 2] [--resolution 0.1]
"""
import argparse
import multiprocessing
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import eodm

ROOT = Path(__file__).resolve().parents[1]


def spin(_):
    x = 0.0
    for i in range(30_000_000):
        x += i * 1e-9
    return x


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cloud")
    ap.add_argument("--eodmc", default=str(ROOT / "build" / "compiler" / "eodmc"))
    ap.add_argument("--tile-size", type=float, default=25.6)
    ap.add_argument("--halo", type=float, default=2)
    ap.add_argument("--resolution", type=float, default=0.1)
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="dask-speedup."))
    try:
        rows = {}
        for w in (1, 2):
            out = work / f"dask{w}.atlas"
            rows.setdefault("eodm.atlas.build", []).append(timed(lambda: eodm.atlas.build(
                [a.cloud], str(out), n_workers=w, eodmc=a.eodmc, tile_size=a.tile_size, halo=a.halo,
                resolution=a.resolution)))
        plan = work / "plan"
        subprocess.run([a.eodmc, "atlas", "plan", a.cloud, "-o", str(plan), "--tile-size", str(a.tile_size), "--halo",
                        str(a.halo), "--resolution", str(a.resolution), "-q"], check=True)
        tiles = next(int(l.split()[1]) for l in (plan / "plan.txt").read_text().splitlines() if l.startswith("tiles "))
        for w in (1, 2):
            for d in ("tiles", "records"):
                shutil.rmtree(plan / d, ignore_errors=True)
                (plan / d).mkdir()
            indices = "\n".join(str(i) for i in range(tiles)) + "\n"
            rows.setdefault("xargs -P W eodmc atlas build-tile", []).append(timed(lambda: subprocess.run(
                ["xargs", "-P", str(w), "-I{}", a.eodmc, "atlas", "build-tile", str(plan), "{}", "--threads", "1", "-q"],
                input=indices, text=True, check=True)))
        for w in (1, 2):
            with multiprocessing.Pool(w) as pool:
                rows.setdefault("a CPU loop in W processes", []).append(timed(lambda: pool.map(spin, range(w))))
        for name, (one, two) in rows.items():
            print(f"{name}: 1: {one:.1f} s, 2: {two:.1f} s, speed-up {one / two * (2 if 'loop' in name else 1):.2f}x")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
