"""eodm.Atlas against eodm.Map of the same source: every query kind, single and numpy batch, in
both metrics, on atlases of several tile sizes and halos (0 too); refresh() onto a new
generation; threads. The atlases are made by eodmc (EODMC, set by ctest), skipped without it."""
import concurrent.futures
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import eodm

from test_eodm import oracle, query_points, random_map

EODMC = os.environ.get("EODMC", "")
pytestmark = pytest.mark.skipif(not EODMC or not os.path.exists(EODMC), reason="EODMC (eodmc's path) is not set")


def atlas_of(tmp_path, name, source, tile, halo):
    out = tmp_path / name
    subprocess.run([EODMC, "atlas", "build", str(source), "-o", str(out), "--tile-size", str(tile), "--halo", str(halo),
                    "-q"], check=True)
    return out


@pytest.mark.parametrize("d,levels,count,seed", [(2, 6, 12, 1), (3, 5, 10, 3)])
@pytest.mark.parametrize("tile,halo", [(4, 0), (8, 1), (16, 3)])
def test_atlas_answers_as_the_map(tmp_path, d, levels, count, seed, tile, halo):
    single, boxes = random_map(tmp_path, d, levels, count, seed)
    atlas = eodm.Atlas(str(atlas_of(tmp_path, "a.atlas", tmp_path / f"map{d}-{seed}.lin", tile, halo)))
    assert atlas.mapped_tiles == 0 and atlas.tile_count >= 1 and atlas.dimension == d
    assert atlas.extent == single.extent and atlas.voxel_size == single.voxel_size
    rng = np.random.default_rng(seed)
    points = query_points(boxes, d, 1 << levels, rng, n=100)
    radii = rng.uniform(0, 3, len(points))
    for metric in ("l1", "euclidean"):
        want = single.distance(points, metric=metric)
        np.testing.assert_allclose(want, oracle(points, boxes, metric), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(atlas.distance(points, metric=metric), want, rtol=1e-9, atol=1e-12)
        assert np.array_equal(atlas.check(points, radii, metric=metric), single.check(points, radii, metric=metric))
        assert np.array_equal(atlas.collides(points, radii, metric=metric), single.collides(points, radii, metric=metric))
        np.testing.assert_allclose(atlas.closest(points, metric=metric).distance, want, rtol=1e-9, atol=1e-12)
        for i in range(0, len(points), 97):
            assert atlas.distance(points[i], metric=metric) == pytest.approx(want[i], rel=1e-9, abs=1e-12)
            assert atlas.collides(points[i], radii[i], metric=metric) == single.collides(points[i], radii[i], metric=metric)
            assert atlas.check(points[i], radii[i], metric=metric) == single.check(points[i], radii[i], metric=metric)
    outside = np.full(d, -1.0)
    assert np.isnan(atlas.distance(outside)) and atlas.check(outside, 0) == eodm.OUTSIDE
    assert "Atlas" in repr(atlas)


@pytest.mark.parametrize("d,levels,count,seed", [(2, 6, 12, 1), (3, 5, 10, 3)])
@pytest.mark.parametrize("tile,halo", [(4, 0), (8, 2)])
def test_atlas_signed_gradient_and_motions_as_the_map(tmp_path, d, levels, count, seed, tile, halo):
    single, boxes = random_map(tmp_path, d, levels, count, seed)
    atlas = eodm.Atlas(str(atlas_of(tmp_path, "a.atlas", tmp_path / f"map{d}-{seed}.lin", tile, halo)))
    rng = np.random.default_rng(seed)
    points = query_points(boxes, d, 1 << levels, rng, n=60)
    ends = points[rng.permutation(len(points))]
    radii = rng.uniform(0, 2, len(points))
    for metric in ("l1", "euclidean"):
        want = single.signed_distance(points, metric=metric)
        assert (want < 0).any()
        np.testing.assert_allclose(atlas.signed_distance(points, metric=metric), want, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(atlas.closest(points, metric=metric).signed_distance, want, rtol=1e-9, atol=1e-12)
        assert atlas.signed_distance(points[0], metric=metric) == pytest.approx(want[0], rel=1e-9, abs=1e-12)
        # Gradients: unit vectors where the map has one (ties may pick another nearest point).
        g, gm = atlas.gradient(points, metric=metric), single.gradient(points, metric=metric)
        norm = np.abs(g).sum(axis=1) if metric == "l1" else np.sqrt((g * g).sum(axis=1))
        has = np.abs(gm).sum(axis=1) > 0
        np.testing.assert_allclose(norm[has], 1.0, rtol=1e-9)
        assert (np.abs(g[~has]).sum(axis=1) == 0).all()
        assert np.mean(np.all(np.abs(g - gm) <= 1e-9, axis=1)) > 0.9
        got, motion = atlas.first_contact(points, ends, radii, metric=metric), single.first_contact(points, ends, radii, metric=metric)
        assert np.array_equal(got.status, motion.status)
        both = ~np.isnan(motion.t)
        assert np.array_equal(np.isnan(got.t), ~both)
        np.testing.assert_allclose(got.t[both], motion.t[both], rtol=0, atol=1e-9)
        one = atlas.first_contact(points[1], ends[1], radii[1], metric=metric)
        assert one.status == motion.status[1]


def test_refresh_moves_to_the_new_generation(tmp_path):
    first, _ = random_map(tmp_path, 3, 5, 10, 7)
    second, _ = random_map(tmp_path, 3, 5, 14, 8)
    directory = atlas_of(tmp_path, "a.atlas", tmp_path / "map3-7.lin", 8, 1)
    atlas = eodm.Atlas(str(directory), max_mapped_bytes=1 << 20)
    points = np.random.default_rng(1).uniform(0, 32, (300, 3))
    np.testing.assert_allclose(atlas.distance(points), first.distance(points), rtol=1e-9)
    assert atlas.refresh() is False
    subprocess.run([EODMC, "atlas", "update", str(directory), str(tmp_path / "map3-8.lin"), "-q"], check=True)
    assert atlas.generation == 1 and atlas.refresh() is True and atlas.generation == 2
    np.testing.assert_allclose(atlas.distance(points), second.distance(points), rtol=1e-9)


def test_threads_share_an_atlas_and_a_missing_tile_raises(tmp_path):
    single, _ = random_map(tmp_path, 3, 5, 10, 9)
    directory = atlas_of(tmp_path, "a.atlas", tmp_path / "map3-9.lin", 4, 1)
    atlas = eodm.Atlas(str(directory), max_mapped_bytes=4096)
    chunks = [np.random.default_rng(s).uniform(0, 32, (2000, 3)) for s in range(8)]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda c: (atlas.distance(c), atlas.refresh()), chunks))
    for c, (g, moved) in zip(chunks, got):
        np.testing.assert_allclose(g, single.distance(c), rtol=1e-9)
        assert moved is False
    shutil.rmtree(directory / "tiles")
    fresh = eodm.Atlas(str(directory))
    with pytest.raises(eodm.Error, match="tiles/"):
        fresh.distance(chunks[0])
    with pytest.raises(eodm.Error, match="manifest"):
        eodm.Atlas(str(tmp_path / "nothing.atlas"))


@pytest.mark.parametrize("which", ["manifest", "tile"])
def test_a_fifo_in_an_atlas_is_refused_without_blocking(tmp_path, which):
    """In a child process with a timeout: opening a FIFO would wait for a writer for ever. The
    manifest is read on open, a tile on its first touch."""
    random_map(tmp_path, 3, 5, 10, 11)
    directory = atlas_of(tmp_path, "a.atlas", tmp_path / "map3-11.lin", 8, 1)
    if which == "manifest":
        victim = directory / "manifest.eodm-atlas"
        call = "eodm.Atlas(path)"
    else:
        victim = sorted((directory / "tiles").iterdir())[0]
        call = "eodm.Atlas(path, check_tile_hashes=False).distance([[x, y, z] for x in range(0, 32, 8) " \
               "for y in range(0, 32, 8) for z in range(0, 32, 8)])"
    victim.unlink()
    os.mkfifo(victim)
    code = f"import eodm, sys\npath = sys.argv[1]\ntry:\n    {call}\nexcept eodm.Error as e:\n    print(e)\n"
    r = subprocess.run([sys.executable, "-c", code, str(directory)], capture_output=True, text=True, timeout=30)
    assert f"{victim}: not a regular file (a FIFO)" in r.stdout, r.stdout + r.stderr
