"""The Python module against a numpy brute-force oracle, on random 2D and 3D maps built in-process,
at the kinds of points the C++ suite queries (uniform, voxel corners, half voxels, on the boxes'
faces, edges and corners, outside); arrays resized by another thread mid-call, threads, robots, and bad input of every kind.
Run by ctest (python/CMakeLists.txt) with the build's eodm on PYTHONPATH."""
import concurrent.futures
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import eodm

# The bundled spherized Panda (maps/samples/, with its licence).
PANDA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "maps", "samples",
                     "vamp_panda_spherized.urdf")


def lin_text(d, levels, nodes):
    """A .lin file of black nodes (base voxel, depth): locational codes root first (docs/cli.md)."""
    edge = 1 << levels
    lines = [f"levels {levels}", " ".join(str(edge) if a < d else "0" for a in range(3))]
    for base, depth in nodes:
        digits = []
        for lv in range(levels - 1, levels - 1 - depth, -1):
            digits.append(str(sum(((base[a] >> lv) & 1) << a for a in range(d))))
        lines.append("".join(digits) + f" {depth}")
    return "\n".join(lines) + "\n"


def random_map(tmp_path, d, levels, count, seed, **options):
    """Random aligned nodes as the obstacles; returns the map and their boxes (m, 2d) in voxels."""
    rng = np.random.default_rng(seed)
    nodes, boxes = [], []
    for _ in range(count):
        depth = int(rng.integers(max(1, levels - 3), levels + 1))
        size = 1 << (levels - depth)
        base = [int(rng.integers(0, 1 << depth)) * size for _ in range(d)]
        nodes.append((base, depth))
        boxes.append(base + [b + size for b in base])
    src = tmp_path / f"map{d}-{seed}.lin"
    src.write_text(lin_text(d, levels, nodes))
    dst = tmp_path / f"map{d}-{seed}.eodm"
    eodm.build(str(src), str(dst), **options)
    return eodm.Map.open(str(dst), verify="full"), np.array(boxes, dtype=float)


def oracle(points, boxes, metric):
    """Distance from each point to the union of the boxes, by brute force."""
    d = points.shape[1]
    lo, hi = boxes[None, :, :d], boxes[None, :, d:]
    p = points[:, None, :]
    gap = np.maximum(0.0, np.maximum(lo - p, p - hi))
    per_box = gap.sum(axis=2) if metric == "l1" else np.sqrt((gap * gap).sum(axis=2))
    return per_box.min(axis=1)


def query_points(boxes, d, edge, rng, n=400):
    """Uniform points, voxel corners, half voxels, and points on the boxes' faces, edges and corners."""
    kinds = [rng.uniform(0, edge, (n, d)),
             rng.integers(0, edge + 1, (n, d)).astype(float),
             rng.integers(0, 2 * edge + 1, (n, d)) / 2.0]
    pick = boxes[rng.integers(0, len(boxes), n)]
    corner = np.where(rng.random((n, d)) < 0.5, pick[:, :d], pick[:, d:])
    kinds.append(corner)
    face = corner.copy()
    free_axis = rng.integers(0, d, n)
    face[np.arange(n), free_axis] = rng.uniform(pick[np.arange(n), free_axis], pick[np.arange(n), d + free_axis])
    kinds.append(face)
    kinds.append(np.clip(corner + rng.choice([-0.5, 0.5, -1, 1], (n, d)), 0, edge))
    return np.concatenate(kinds)


@pytest.mark.parametrize("d,levels,count,seed", [(2, 6, 12, 1), (2, 7, 30, 2), (3, 5, 10, 3), (3, 6, 25, 4)])
@pytest.mark.parametrize("max_list_length", [16, 0])  # lists and bricks; faces everywhere
def test_answers_equal_the_oracle(tmp_path, d, levels, count, seed, max_list_length):
    m, boxes = random_map(tmp_path, d, levels, count, seed, max_list_length=max_list_length)
    edge = 1 << levels
    rng = np.random.default_rng(seed)
    pts = query_points(boxes, d, edge, rng)
    for metric in ("l1", "euclidean"):
        want = oracle(pts, boxes, metric)
        got = m.distance(pts, metric=metric)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12, err_msg=metric)
        # Contact collides; a hair less does not.
        assert m.collides(pts, want, metric=metric).all()
        below = want > 1e-6
        assert not m.collides(pts[below], want[below] * (1 - 1e-9) - 1e-12, metric=metric).any()
        codes = m.check(pts, want, metric=metric)
        assert codes.dtype == np.uint8 and (codes == eodm.COLLISION).all()
        c = m.closest(pts, metric=metric)
        np.testing.assert_allclose(c.distance, want, rtol=1e-9, atol=1e-12)
        assert (c.depth >= 0).all()
        # Outside, the point it names is an obstacle point at that distance; inside, a free point
        # at minus the signed distance.
        outside = want > 0
        delta = np.abs(c.point - pts)
        reach = delta.sum(axis=1) if metric == "l1" else np.sqrt((delta * delta).sum(axis=1))
        np.testing.assert_allclose(reach[outside], want[outside], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(oracle(c.point[outside], boxes, metric), 0, atol=1e-9)
        np.testing.assert_allclose(c.signed_distance[outside], want[outside], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(reach[~outside], -c.signed_distance[~outside], rtol=1e-9, atol=1e-9)
        assert (c.signed_distance[~outside] <= 0).all()
    # One point: scalars.
    assert isinstance(m.distance(pts[0]), float)
    assert m.distance(pts[0]) == pytest.approx(oracle(pts[:1], boxes, "l1")[0], rel=1e-9, abs=1e-12)
    assert isinstance(m.collides(pts[0], 0.5), bool)
    assert m.check(pts[0], 0.5) in (eodm.FREE, eodm.COLLISION)


def free_voxels(boxes, d, edge):
    """Every voxel no box holds, as unit boxes (m, 2d)."""
    grid = np.stack(np.meshgrid(*[np.arange(edge)] * d, indexing="ij"), axis=-1).reshape(-1, d).astype(float)
    black = oracle(grid + 0.5, boxes, "l1") == 0
    cells = grid[~black]
    return np.concatenate([cells, cells + 1], axis=1)


@pytest.mark.parametrize("d,levels,seed", [(2, 5, 11), (3, 4, 12)])
def test_signed_distance_equals_the_oracle(tmp_path, d, levels, seed):
    """Inside obstacles, minus the distance to the nearest free voxel; closest names that point."""
    m, boxes = random_map(tmp_path, d, levels, 12, seed)
    edge = 1 << levels
    free = free_voxels(boxes, d, edge)
    pts = query_points(boxes, d, edge, np.random.default_rng(seed))
    for metric in ("l1", "euclidean"):
        outside = oracle(pts, boxes, metric)
        want = np.where(outside > 0, outside, -oracle(pts, free, metric))
        np.testing.assert_allclose(m.signed_distance(pts, metric=metric), want, rtol=1e-9, atol=1e-12)
        assert m.signed_distance(pts[0], metric=metric) == pytest.approx(want[0], rel=1e-9, abs=1e-12)
        c = m.closest(pts, metric=metric)
        np.testing.assert_allclose(c.signed_distance, want, rtol=1e-9, atol=1e-12)
        inside = want < 0
        np.testing.assert_allclose(oracle(c.point[inside], free, metric), 0, atol=1e-9)
        g = m.gradient(pts[inside], metric=metric)
        norm = np.abs(g).sum(axis=1) if metric == "l1" else np.sqrt((g * g).sum(axis=1))
        np.testing.assert_allclose(norm, 1, rtol=1e-12)


def test_first_contact_never_misses(tmp_path):
    """Against dense samples of each segment: a sampled contact means a collision no later than it."""
    m, boxes = random_map(tmp_path, 3, 5, 10, 13)
    rng = np.random.default_rng(13)
    start, end = rng.uniform(0, 32, (300, 3)), rng.uniform(0, 32, (300, 3))
    radii = rng.uniform(0, 2, 300)
    for metric in ("l1", "euclidean"):
        motion = m.first_contact(start, end, radii, metric=metric)
        assert motion.status.dtype == np.uint8 and motion.t.shape == (300,)
        ts = np.linspace(0, 1, 2001)
        for i in range(300):
            samples = start[i] + ts[:, None] * (end[i] - start[i])
            hit = oracle(samples, boxes, metric) <= radii[i]
            if hit.any():
                assert motion.status[i] == eodm.COLLISION and motion.t[i] <= ts[hit.argmax()] + 1e-12
            if motion.status[i] == eodm.FREE:
                assert np.isnan(motion.t[i])
        one = m.first_contact(start[0], end[0], radii[0], metric=metric)
        assert one.status == motion.status[0] and (one.t == motion.t[0] or np.isnan(one.t))
    with pytest.raises(ValueError):
        m.first_contact(start, end[:5], 1.0)


def test_outside_nan_and_properties(tmp_path):
    m, boxes = random_map(tmp_path, 3, 5, 8, 9)
    assert (m.dimension, m.levels, m.voxel_size) == (3, 5, 1.0)
    assert m.origin == (0.0, 0.0, 0.0) and m.extent == ((0.0,) * 3, (32.0,) * 3)
    assert m.nbytes == os.path.getsize(tmp_path / "map3-9.eodm")
    bad = np.array([[-1.0, 5, 5], [5, 5, 33], [math.nan, 1, 1], [math.inf, 1, 1]])
    assert np.isnan(m.distance(bad)).all()
    assert (m.check(bad, 1.0) == eodm.OUTSIDE).all()
    assert m.collides(bad, 1.0).all()  # a planner must not leave the map
    c = m.closest(bad)
    assert (c.depth == -1).all() and np.isnan(c.point).all()
    assert (m.gradient(bad) == 0).all()


def test_every_call_defaults_to_l1_and_metric_names_ignore_case(tmp_path):
    m, boxes = random_map(tmp_path, 3, 5, 8, 5)
    rng = np.random.default_rng(5)
    pts = rng.uniform(0, 32, (200, 3))
    away = m.distance(pts) > 1e-9
    g = m.gradient(pts)
    np.testing.assert_array_equal(g, m.gradient(pts, metric="l1"))
    # A unit vector in the L1 norm, where there is an obstacle to point away from.
    np.testing.assert_allclose(np.abs(g[away]).sum(axis=1), 1, rtol=1e-12)
    for name in ("L1", "Euclidean", "EUCLIDEAN", "l2", "L2"):
        want = "l1" if name.lower() == "l1" else "euclidean"
        np.testing.assert_array_equal(m.distance(pts, metric=name), m.distance(pts, metric=want))
        np.testing.assert_array_equal(m.gradient(pts, metric=name), m.gradient(pts, metric=want))


def test_an_array_resized_by_another_thread_during_a_batch_is_harmless(tmp_path):
    """The GIL is released while a batch runs: another thread's resize(refcheck=False) frees the
    caller's buffer (numpy allows it even with a buffer export held), so the call reads its own
    copy. Run in a child process, so that a crash fails the test instead of the suite."""
    m, boxes = random_map(tmp_path, 3, 6, 30, 8)
    path = tmp_path / "map3-8.eodm"
    code = """
import sys, threading, time
import numpy as np
import eodm
m = eodm.Map.open(sys.argv[1])
rng = np.random.default_rng(3)
for call in ("distance", "collides", "check", "closest", "gradient", "first_contact"):
    pts, radii, ends = rng.uniform(0, 64, (400000, 3)), rng.uniform(0, 2, 400000), rng.uniform(0, 64, (400000, 3))
    want = len(pts)
    def resize():
        time.sleep(0.005)
        for a in (pts, radii, ends):
            a.resize((1,) + a.shape[1:], refcheck=False)
    t = threading.Thread(target=resize)
    t.start()
    if call in ("collides", "check"):
        got = getattr(m, call)(pts, radii)
    elif call == "first_contact":
        got = m.first_contact(pts, ends, radii).status
    else:
        got = getattr(m, call)(pts)
    t.join()
    assert len(got if call != "closest" else got.distance) == want, call
print("ok")
"""
    r = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stdout, r.stderr)


def test_other_dtypes_and_layouts_give_the_same_answers(tmp_path):
    m, boxes = random_map(tmp_path, 3, 5, 10, 5)
    pts = np.random.default_rng(1).integers(0, 32, (200, 3))
    want = m.distance(pts.astype(float))
    np.testing.assert_array_equal(m.distance(pts), want)  # int64
    np.testing.assert_array_equal(m.distance(pts.astype(np.float32)), want)
    np.testing.assert_array_equal(m.distance(np.asfortranarray(pts.astype(float))), want)
    np.testing.assert_array_equal(m.distance(pts.astype(float).T.copy().T), want)
    np.testing.assert_array_equal(m.distance(pts.tolist()), want)


def test_threads_agree_with_one(tmp_path):
    m, boxes = random_map(tmp_path, 3, 6, 30, 6)
    pts = np.random.default_rng(2).uniform(0, 64, (20000, 3))
    want = m.distance(pts, metric="euclidean")
    chunks = np.array_split(pts, 16)
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        got = list(pool.map(lambda c: m.distance(c, metric="euclidean"), chunks))
        hits = list(pool.map(lambda c: m.collides(c, 2.0, metric="euclidean"), chunks))
    np.testing.assert_array_equal(np.concatenate(got), want)
    np.testing.assert_array_equal(np.concatenate(hits), want <= 2.0)


def test_bytes_and_memoryview_open_the_same_map(tmp_path):
    m, boxes = random_map(tmp_path, 2, 6, 12, 7)
    data = (tmp_path / "map2-7.eodm").read_bytes()
    pts = np.random.default_rng(3).uniform(0, 64, (300, 2))
    for buf in (data, bytearray(data), memoryview(data)):
        np.testing.assert_array_equal(eodm.Map.from_bytes(buf).distance(pts), m.distance(pts))


def test_bad_input_of_every_kind(tmp_path):
    with pytest.raises(eodm.Error, match="cannot open for reading"):
        eodm.Map.open(str(tmp_path / "missing.eodm"))
    corrupt = tmp_path / "corrupt.eodm"
    corrupt.write_bytes(b"EODM\r\n\x1a\n" + b"\0" * 600)
    with pytest.raises(eodm.Error, match="corrupt.eodm: byte"):
        eodm.Map.open(str(corrupt))
    assert issubclass(eodm.Error, RuntimeError)
    with pytest.raises(eodm.Error):
        eodm.Map.from_bytes(b"not a map")
    m, _ = random_map(tmp_path, 3, 5, 6, 8)
    with pytest.raises(ValueError, match=r"shape \(n, 3\) or \(3,\).*got shape \(4, 2\)"):
        m.distance(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"got shape \(2, 3, 3\)"):
        m.distance(np.zeros((2, 3, 3)))
    with pytest.raises(ValueError, match=r"radii must be a number or have shape \(4,\)"):
        m.collides(np.zeros((4, 3)), np.ones(3))
    with pytest.raises(ValueError, match="metric must be"):
        m.distance(np.zeros(3), metric="manhattan")
    with pytest.raises(ValueError, match="verify must be"):
        eodm.Map.open(str(tmp_path / "map3-8.eodm"), verify="some")
    # A NaN, None or negative radius is an error (the C++ runtime fails closed instead); NaN
    # points are outside.
    for bad in (math.nan, None, -1.0, np.array([1.0, math.nan])):
        for call in (m.check, m.collides):
            for metric in ("l1", "euclidean"):
                with pytest.raises(ValueError, match=r"radii must be numbers >= 0"):
                    call(np.array([[5.0, 5, 5], [1, 1, 1]]), bad, metric=metric)
    assert m.check(np.array([math.nan, 5, 5]), 1.0) == eodm.OUTSIDE
    # The compiler's errors, with eodmc's messages.
    bad = tmp_path / "bad.lin"
    bad.write_text("levels 3\n8 8 8\n709 3\n")
    with pytest.raises(eodm.Error, match=r"bad.lin:3"):
        eodm.build(str(bad), str(tmp_path / "never.eodm"))
    assert not (tmp_path / "never.eodm").exists()
    with pytest.raises(TypeError, match="unexpected option 'max_lists'"):
        eodm.build(str(bad), str(tmp_path / "never.eodm"), max_lists=3)
    with pytest.raises(ValueError, match="does not apply to"):
        eodm.build(str(bad), str(tmp_path / "never.eodm"), unknown="occupied")
    with pytest.raises(eodm.Error, match="map.txt: unknown input format"):
        eodm.build(str(tmp_path / "map.txt"), str(tmp_path / "never.eodm"))
    # A path with a NUL in it would be cut there by the file system: refused.
    for call in (lambda: eodm.build(str(bad), str(tmp_path / "out\0.eodm")),
                 lambda: eodm.build(str(bad) + "\0x", str(tmp_path / "never.eodm")),
                 lambda: eodm.info(str(tmp_path / "map3-8.eodm") + "\0"),
                 lambda: eodm.Map.open(str(tmp_path / "map3-8.eodm") + "\0x"),
                 lambda: eodm.Robot.from_urdf("robot\0.urdf")):
        with pytest.raises(ValueError, match="must not contain a NUL character"):
            call()
    assert not (tmp_path / "out").exists()
    # The source is never the output, by its own name or a link to it.
    good = tmp_path / "good.lin"
    good.write_text("levels 2\n4 4 0\n0 2\n")
    os.symlink(good, tmp_path / "link.lin")
    for out in (good, tmp_path / "link.lin"):
        with pytest.raises(eodm.Error, match="is the input .*good.lin itself"):
            eodm.build(str(good), str(out))
        assert good.read_text() == "levels 2\n4 4 0\n0 2\n"


@pytest.mark.parametrize("call", ["eodm.info(path)", "eodm.Map.open(path)", "eodm.Map.open(path, verify='full')",
                                  "eodm.build(path, path + '.eodm')"])
def test_a_fifo_is_refused_without_blocking(tmp_path, call):
    """In a child process with a timeout: opening a FIFO would wait for a writer for ever."""
    fifo = tmp_path / ("pipe.lin" if "build" in call else "pipe.eodm")
    os.mkfifo(fifo)
    code = f"import eodm, sys\npath = sys.argv[1]\ntry:\n    {call}\nexcept eodm.Error as e:\n    print(e)\n"
    r = subprocess.run([sys.executable, "-c", code, str(fifo)], capture_output=True, text=True, timeout=30)
    assert f"{fifo}: not a regular file (a FIFO)" in r.stdout, r.stdout + r.stderr


def test_info_is_the_header(tmp_path):
    m, boxes = random_map(tmp_path, 3, 5, 6, 10)
    i = eodm.info(str(tmp_path / "map3-10.eodm"))
    assert i["format"].startswith("2.") and i["dimension"] == 3 and i["levels"] == 5
    assert i["file_bytes"] == m.nbytes and i["nodes"] == m.node_count and i["leaves"] == m.leaf_count
    assert set(i["sections"]) >= {"Nodes", "Boxes", "BoxTree", "Build"}
    eodm.build(str(tmp_path / "map3-10.lin"), str(tmp_path / "packed.eodm.zst"), zstd=True)
    p = eodm.info(str(tmp_path / "packed.eodm.zst"))
    assert p["packed"] and p["file_bytes"] == i["file_bytes"]


def crc32c(data):
    """CRC-32C (Castagnoli, reflected), as format/include/eodm/crc32c.hpp computes it."""
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


@pytest.mark.skipif(not shutil.which("zstd"), reason="no zstd command to pack the damaged maps with")
def test_info_refuses_the_packed_headers_eodmc_info_refuses(tmp_path):
    """A packed map's header is checked by the compiler library's one check, as `eodmc info`
    checks it: a wrong checksum, and a dimension no map has under a right one."""
    random_map(tmp_path, 3, 5, 6, 12)
    good = bytearray((tmp_path / "map3-12.eodm").read_bytes())
    bad_crc = bytearray(good)
    bad_crc[56] ^= 1  # a bit of the voxel size, under the old checksum
    bad_dimension = bytearray(good)
    bad_dimension[12] = 5
    bad_dimension[108:112] = b"\0\0\0\0"
    bad_dimension[108:112] = crc32c(bytes(bad_dimension[:512])).to_bytes(4, "little")
    for name, data, why in [("crc", bad_crc, "checksum does not match"), ("dimension", bad_dimension, "not one this")]:
        raw = tmp_path / f"{name}.eodm"
        raw.write_bytes(bytes(data))
        subprocess.run(["zstd", "-q", "-f", str(raw), "-o", str(raw) + ".zst"], check=True)
        with pytest.raises(eodm.Error, match=why):
            eodm.info(str(raw) + ".zst")


def test_robot_pose_and_check(tmp_path):
    robot = eodm.Robot.from_urdf(PANDA)
    assert robot.dof == 7 and robot.sphere_count > 0 and len(robot.joint_names) == 7
    m, boxes = random_map(tmp_path, 3, 6, 40, 11)
    rng = np.random.default_rng(4)
    lo, hi = np.array(robot.lower_limits), np.array(robot.upper_limits)
    q = rng.uniform(lo, hi, (50, 7))
    base = np.array([32.0, 32.0, 20.0])
    collides = robot.collides(m, q, base=base, units_per_metre=20.0)
    for i in range(len(q)):
        pose = robot.pose(q[i], base=base, units_per_metre=20.0)
        r = robot.check(m)
        assert r.collides == collides[i]
        want = m.distance(pose.centres, metric="euclidean")
        np.testing.assert_allclose(r.distance, want, rtol=1e-12)
        free = (want > pose.radii) & ~np.isnan(want)
        np.testing.assert_array_equal(r.status == eodm.FREE, free)
        assert r.first_hit == (None if free.all() else int(np.argmin(free)))
        np.testing.assert_array_equal(pose.check(m).status, r.status)
    with pytest.raises(ValueError, match=r"joints must have shape \(7,\)"):
        robot.pose(np.zeros(6))
    with pytest.raises(eodm.Error):
        eodm.Robot.from_urdf(str(tmp_path / "missing.urdf"))


@pytest.mark.skipif(not os.path.exists(PANDA), reason="the shared Panda URDF is absent (../shared)")
def test_robot_motion_is_certified(tmp_path):
    """check_motion finds every collision that poses every 1/500 of the motion find."""
    m, _ = random_map(tmp_path, 3, 6, 30, 21)
    robot = eodm.Robot.from_urdf(PANDA)
    rng = np.random.default_rng(21)
    lo, hi = np.array(robot.lower_limits), np.array(robot.upper_limits)
    base = np.array([32.0, 32.0, 24.0])
    found = 0
    for _ in range(12):
        q0, q1 = rng.uniform(lo, hi), rng.uniform(lo, hi)
        motion = robot.check_motion(m, q0, q1, base=base, units_per_metre=20.0)
        states = q0 + np.linspace(0, 1, 501)[:, None] * (q1 - q0)
        sampled = robot.collides(m, states, base=base, units_per_metre=20.0)
        if sampled.any():
            found += 1
            assert motion.status != eodm.FREE and motion.t <= np.linspace(0, 1, 501)[sampled.argmax()] + 1e-12
    assert found > 0
    with pytest.raises(ValueError):
        robot.check_motion(m, q0[:3], q1, base=base)


def test_points_of_the_wrong_width_are_refused(tmp_path):
    """A (4,) array is not one 3D point, nor (n, 2) points of a 3D map: every call says so."""
    m, _ = random_map(tmp_path, 3, 4, 4, 31)
    for bad in (np.zeros(4), np.zeros(2), np.zeros((5, 2)), np.zeros((5, 4)), np.zeros((2, 3, 3))):
        for call in (lambda p: m.distance(p), lambda p: m.signed_distance(p), lambda p: m.collides(p, 1.0),
                     lambda p: m.check(p, 1.0), lambda p: m.closest(p), lambda p: m.gradient(p)):
            with pytest.raises(ValueError):
                call(bad)


def test_point_clouds_build_with_the_table_options(tmp_path):
    """A PCD cloud through eodm.build, with the point-cloud options of eodmc build."""
    rng = np.random.default_rng(4)
    points = np.round(rng.uniform(0.0, 3.0, size=(200, 3)), 3)
    src = tmp_path / "cloud.pcd"
    src.write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 200\nHEIGHT 1\nPOINTS 200\nDATA ascii\n" +
                   "".join(f"{x} {y} {z}\n" for x, y, z in points))
    eodm.build(str(src), str(tmp_path / "cloud.eodm"), resolution=0.25, min_points=1)
    m = eodm.Map.open(str(tmp_path / "cloud.eodm"), verify="full")
    # The oracle: the voxels [k r, (k + 1) r) the float points fall in, r = 0.25 (exact in binary).
    voxels = np.unique(np.floor(points.astype(np.float32).astype(float) / 0.25), axis=0)
    boxes = np.hstack([voxels * 0.25, voxels * 0.25 + 0.25])
    queries = rng.uniform(0.0, 3.0, size=(300, 3))
    np.testing.assert_allclose(m.distance(queries), oracle(queries, boxes, "l1"), rtol=1e-9, atol=1e-12)
    eodm.build(str(src), str(tmp_path / "rays.eodm"), resolution=0.25, free_space="rays", unknown="occupied",
               sensor_origin=[1.51, 1.49, 1.52])
    with pytest.raises(ValueError, match="a point cloud needs --resolution"):
        eodm.build(str(src), str(tmp_path / "never.eodm"))
    with pytest.raises(ValueError, match="--free-space rays changes nothing"):
        eodm.build(str(src), str(tmp_path / "never.eodm"), resolution=0.25, free_space="rays")
    bad = tmp_path / "bad.pcd"
    header, body = src.read_text().split("DATA ascii\n")
    bad.write_text(header + "DATA ascii\n1 2\n" + body)
    with pytest.raises(eodm.Error, match="bad.pcd:9: a point of 2 values"):
        eodm.build(str(bad), str(tmp_path / "never.eodm"), resolution=0.25)
