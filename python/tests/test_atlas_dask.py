"""eodm.atlas.build on Dask against `eodmc atlas build` of the same clouds with the same options: the
same tile bytes and manifest (every file of the atlas directory), on a LocalCluster of two worker
processes on 127.0.0.1, from a binary PCD cloud written here and from the shared FAST-LIO map; a
worker killed mid-tile (its eodmc killed too) makes that tile be run again with the same result,
and nothing partial is ever under a tile's name; a failing tile raises eodm.Error naming it and
eodmc's message after its retries. Run by ctest as Python.AtlasDask with /usr/bin/python3, whose
python3-distributed the pyenv interpreter lacks; skipped without distributed or EODMC."""
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import distributed
except ImportError as e:  # the ctest registration reports this text as a skip
    pytest.skip(f"eodm-dask-skipped: {sys.executable} cannot import distributed ({e}); Debian: python3-distributed",
                allow_module_level=True)

import eodm

EODMC = os.environ.get("EODMC", "")
if not EODMC or not os.path.exists(EODMC):
    pytest.skip("eodm-dask-skipped: EODMC (eodmc's path) is not set", allow_module_level=True)
FASTLIO = Path(os.environ.get("EODM_SHARED_DIR", Path(__file__).resolve().parents[2] / ".." / "shared")) / \
    "maps" / "pointclouds" / "fastlio_mid360_scans.pcd"


def write_binary_pcd(path, points):
    """A binary PCD v0.7 cloud of x y z F4 and an intensity F4, as FAST-LIO writes them."""
    n = len(points)
    header = ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
              f"TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n")
    records = np.zeros((n, 4), dtype="<f4")
    records[:, :3] = points
    records[:, 3] = np.arange(n) % 7
    path.write_bytes(header.encode() + records.tobytes())


@pytest.fixture(scope="module")
def small_cloud(tmp_path_factory):
    """Walls, a floor and clutter over 8 x 6 x 3 m: with 0.25 m voxels and 2 m tiles, 4 x 4 x 2 tiles."""
    rng = np.random.default_rng(26)
    parts = [np.column_stack([rng.uniform(0, 8, 3000), rng.uniform(0, 6, 3000), np.full(3000, 0.05)]),
             np.column_stack([np.full(1500, 3.1), rng.uniform(0, 6, 1500), rng.uniform(0, 3, 1500)]),
             np.column_stack([rng.uniform(0, 8, 1500), np.full(1500, 4.6), rng.uniform(0, 3, 1500)]),
             rng.uniform((0, 0, 0), (8, 6, 3), (400, 3))]
    path = tmp_path_factory.mktemp("cloud") / "room.pcd"
    write_binary_pcd(path, np.concatenate(parts))
    return path


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address="127.0.0.1:0") as c, distributed.Client(c) as client:
        yield client


def flags(options):
    """eodmc's flags, written out here as docs/cli.md spells them (not by eodm.atlas's mapping)."""
    args = []
    for k, v in options.items():
        args += ["--" + k.replace("_", "-"), *(map(str, v) if k == "bbox" else [str(v)])]
    return args


def reference(tmp_path, sources, options):
    out = tmp_path / "reference.atlas"
    same = {k: v for k, v in options.items() if k != "threads"}  # build-tile's alone: the same bytes for any
    subprocess.run([EODMC, "atlas", "build", *map(str, sources), "-o", str(out), *flags(same), "-q"], check=True)
    return out


def files_of(directory):
    """Every file of an atlas directory (manifest, generations, tiles) and its bytes; the writer's
    lock file is empty."""
    return {str(p.relative_to(directory)): p.read_bytes() for p in sorted(Path(directory).rglob("*")) if p.is_file()}


SMALL = dict(tile_size=2, halo=0.5, resolution=0.25)


@pytest.mark.parametrize("options", [SMALL, dict(SMALL, min_points=2, margin=2),
                                     dict(SMALL, bbox=(0.5, 0.25, 0.0, 7.0, 5.5, 2.5)), dict(SMALL, threads=2)])
def test_local_cluster_builds_the_bytes_of_eodmc(tmp_path, small_cloud, cluster, options):
    want = files_of(reference(tmp_path, [small_cloud], options))
    summary = eodm.atlas.build(small_cloud, tmp_path / "dask.atlas", client=cluster, eodmc=EODMC, **options)
    got = files_of(tmp_path / "dask.atlas")
    assert got.keys() == want.keys() and got == want
    tiles = [k for k in got if k.startswith("tiles/")]
    assert summary["generation"] == 1 and summary["files"] == len(tiles) > 1 and summary["tiles"] >= 16
    assert sorted(os.listdir(tmp_path)) == ["dask.atlas", "reference.atlas"]  # the plan, beside it, is gone
    atlas = eodm.Atlas(str(tmp_path / "dask.atlas"))
    assert atlas.tile_count == summary["tiles"]


def test_fastlio_cloud_on_the_cluster_is_eodmc_s(tmp_path, cluster):
    if not FASTLIO.exists():
        pytest.skip(f"the shared FAST-LIO cloud {FASTLIO} is absent")
    options = dict(tile_size=51.2, halo=0.5, resolution=0.2)
    want = files_of(reference(tmp_path, [FASTLIO], options))
    summary = eodm.atlas.build(str(FASTLIO), tmp_path / "dask.atlas", client=cluster, eodmc=EODMC, **options)
    assert files_of(tmp_path / "dask.atlas") == want
    assert summary["tiles"] == 72


def test_without_a_client_a_local_cluster_is_made_and_closed(tmp_path, small_cloud):
    want = files_of(reference(tmp_path, [small_cloud], SMALL))
    eodm.atlas.build([small_cloud], tmp_path / "dask.atlas", n_workers=2, eodmc=EODMC, **SMALL)
    assert files_of(tmp_path / "dask.atlas") == want


# Runs eodmc, except for tile VICTIM's first attempt: that one starts eodmc build-tile, kills it
# while it has its tile open for writing (an O_TMPFILE in PLAN/tiles, not yet linked under a name;
# where the poll misses that window, as it ends), and then kills the Dask worker running the task
# (its parent) with SIGKILL, as a machine lost mid-tile. The marker file says which worker, and
# whether the tile was caught half written.
KILLER = r"""
import os, signal, subprocess, sys
real, marker, victim, args = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]


def writing_its_tile(pid):
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            if "/tiles/" in os.readlink(f"/proc/{pid}/fd/{fd}"):
                return True
    except OSError:  # it ended, or closed the descriptor meanwhile
        pass
    return False


if args[:2] == ["atlas", "build-tile"] and args[3] == victim:
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        pass
    else:
        child = subprocess.Popen([real, *args])
        caught = False
        while not caught and child.poll() is None:
            caught = writing_its_tile(child.pid)
        child.kill()
        child.wait()
        os.write(fd, f"{os.getppid()} {int(caught)}".encode())
        os.close(fd)
        os.kill(os.getppid(), signal.SIGKILL)
        os._exit(1)
os.execv(real, [real, *args])
"""


def test_a_worker_killed_mid_tile_is_retried_and_nothing_partial_is_committed(tmp_path, small_cloud):
    want = files_of(reference(tmp_path, [small_cloud], SMALL))
    killer = tmp_path / "killer.py"
    killer.write_text(KILLER)
    marker = tmp_path / "killed-worker"
    victim = 21  # a tile with walls and floor in its reach
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address="127.0.0.1:0") as c, distributed.Client(c) as client:
        summary = eodm.atlas.build(small_cloud, tmp_path / "dask.atlas", client=client, plan=tmp_path / "plan",
                         eodmc=[sys.executable, str(killer), EODMC, str(marker), str(victim)], **SMALL)
    worker, caught = map(int, marker.read_text().split())  # the victim's first attempt killed this worker:
    with pytest.raises(ProcessLookupError):
        os.kill(worker, 0)
    got = files_of(tmp_path / "dask.atlas")
    assert got == want
    # The plan kept: in its tiles/ only whole tiles, the reference's (the half-written one never
    # had a name: eodmc writes an O_TMPFILE and links it when whole), one record per tile.
    print(f"tile {victim}'s eodmc killed {'while writing its tile' if caught else 'as it ended'}")
    tiles = {k: v for k, v in want.items() if k.startswith("tiles/")}
    assert {"tiles/" + p.name: p.read_bytes() for p in (tmp_path / "plan" / "tiles").iterdir()} == tiles
    assert sorted(p.name for p in (tmp_path / "plan" / "records").iterdir()) == sorted(f"{i}.rec" for i in range(summary["tiles"]))


FAILER = r"""
import os, sys
real, counter, victim, args = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
if args[:2] == ["atlas", "build-tile"] and args[3] == victim:
    with open(counter, "a") as f:
        f.write("x")
    sys.stderr.write("eodmc: plan/buckets/" + victim + ".pts: byte 12: a voxel outside the tile's reach\n")
    sys.exit(1)
os.execv(real, [real, *args])
"""


def test_a_failing_tile_raises_naming_it_after_its_retries(tmp_path, small_cloud, cluster):
    failer = tmp_path / "failer.py"
    failer.write_text(FAILER)
    counter = tmp_path / "attempts"
    with pytest.raises(eodm.Error, match=r"tile 5 of .*: eodmc: plan/buckets/5.pts: byte 12: a voxel outside"):
        eodm.atlas.build(small_cloud, tmp_path / "dask.atlas", client=cluster, retries=1,
                         eodmc=[sys.executable, str(failer), EODMC, str(counter), "5"], **SMALL)
    assert counter.read_text() == "xx"  # the first attempt and one retry
    assert sorted(os.listdir(tmp_path)) == ["attempts", "failer.py"]  # no atlas, no plan left


def test_a_bad_option_raises_with_eodmc_s_message(tmp_path, small_cloud, cluster):
    with pytest.raises(eodm.Error, match=r"eodmc atlas plan: .*halo"):
        eodm.atlas.build(small_cloud, tmp_path / "dask.atlas", client=cluster, eodmc=EODMC, tile_size=2, halo=-1,
                         resolution=0.25)
    with pytest.raises(TypeError, match="tile_size"):
        eodm.atlas.build(small_cloud, tmp_path / "dask.atlas", client=cluster, eodmc=EODMC, resolution=0.25)
    assert os.listdir(tmp_path) == []


def test_eodmc_is_found_as_the_package_s(monkeypatch):
    assert eodm.atlas.find_eodmc() == EODMC
    monkeypatch.delenv("EODMC")  # then the build tree's, beside build/python/eodm
    assert os.path.samefile(eodm.atlas.find_eodmc(), EODMC)


def test_options_become_eodmc_s_flags():
    assert eodm.atlas._flags(dict(tile_size=25.6, halo=1, bbox=(0, 1.5, 2, 3, 4, 5), origin=[1, 2.25, 0],
                                  max_memory="2G", quiet_flag=True, skipped=False, nothing=None)) == \
        ["--tile-size", "25.6", "--halo", "1", "--bbox", "0", "1.5", "2", "3", "4", "5", "--origin", "1,2.25,0",
         "--max-memory", "2G", "--quiet-flag"]
    with pytest.raises(TypeError, match="'tile-size'"):
        eodm.atlas._flags({"tile-size": 2})
    with pytest.raises(TypeError, match="'output'"):
        eodm.atlas._flags({"output": "x"})
