#!/usr/bin/env python3
"""The viewer end to end in headless Chromium (docs/viewer.md): `eodmc view` serves a bundled 2D
map and a 3D map; for each, real mouse events place spheres at known points, and the panel's
distance must equal the native runtime's (`eodmc query`) within 1e-9 and its status the query's;
a screenshot of each view is saved; the page must make no request outside 127.0.0.1. MovingAI
grids (one written here, and a shared city map when present) are read back from the canvas and
must match their .map text with its first row on top, as `eodmc render` draws them. The same
maps as atlases (`eodmc atlas build`) are served as directories: the panel against `eodmc query
DIR` (eodm::Atlas natively), the module's atlas against it at random points, the arm against
`eodmc query --robot` on the single map of the same source.

    viewer_test.py EODMC WEB_DIR MAPS_DIR SCREENSHOT_DIR

Driven over the DevTools protocol (python3-websocket); exits 77 (skipped) when Chromium, the
websocket module or the WebAssembly module is missing."""
import base64
import json
import os
import random
import subprocess
import sys
import tempfile

SKIP = 77
eodmc, web_dir, maps_dir, shots = sys.argv[1:5]

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from browser import CHROMIUM, Browser, websocket  # noqa: E402 (beside this file)

if websocket is None:
    print("skipped: python3-websocket is not installed (Debian: python3-websocket)")
    sys.exit(SKIP)
if not CHROMIUM:
    print("skipped: Chromium is not installed (Debian: chromium)")
    sys.exit(SKIP)
if not os.path.exists(os.path.join(web_dir, "eodm_wasm.wasm")):
    print(f"skipped: {web_dir}/eodm_wasm.wasm is not built (web/build.sh needs emscripten)")
    sys.exit(SKIP)


def native(map_path, point, radius, metric, signed=False):
    """The native runtime's answer: `eodmc query` at one point (the signed distance with `signed`)."""
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as q:
        q.write(" ".join(repr(c) for c in point) + f" {radius!r}\n")
    out = subprocess.run([eodmc, "query", map_path, "--in", q.name, "--metric", metric, "--closest"]
                         + (["--signed"] if signed else []), capture_output=True, text=True, check=True)
    os.unlink(q.name)
    rows = out.stdout.splitlines()
    header, values = rows[0].split(","), rows[1].split(",")
    return dict(zip(header, values))


def native_segment(map_path, a, b, radius, metric):
    """`eodmc query --segments` for one motion: its status and first contact."""
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as q:
        q.write(" ".join(repr(c) for c in list(a) + list(b)) + f" {radius!r}\n")
    out = subprocess.run([eodmc, "query", map_path, "--segments", q.name, "--metric", metric],
                         capture_output=True, text=True, check=True)
    os.unlink(q.name)
    rows = out.stdout.splitlines()
    return dict(zip(rows[0].split(","), rows[1].split(",")))


def set_control(browser, name, value, event="change"):
    browser.eval(f"(() => {{ const s = document.getElementById('{name}'); s.value = '{value}';"
                 f" s.dispatchEvent(new Event('{event}')); return true; }})()")
    browser.settle()


def check_signed_and_segment(browser, map_path, shot_name, metric, left, top):
    """The signed field's panel value against `eodmc query --signed`, and a dragged motion
    against `eodmc query --segments`."""
    width = browser.eval("document.getElementById('map').getBoundingClientRect().width")
    height = browser.eval("document.getElementById('map').getBoundingClientRect().height")
    set_control(browser, "field", "1")
    for fx, fy in [(0.5, 0.5), (0.3, 0.7)]:
        x, y = round(left + fx * width), round(top + fy * height)
        browser.mouse("mousePressed", x, y, 1)
        browser.mouse("mouseReleased", x, y, 0)
        s = browser.eval("window.eodmViewer.sphere()")
        got = float(browser.eval("document.getElementById('signed').textContent"))
        want = float(native(map_path, s["centre"], s["radius"], metric, signed=True)["distance"])
        if abs(got - want) > 1e-9 * max(1.0, abs(want)):
            failures.append(f"{shot_name} {metric} at {s['centre']}: the page's signed distance is {got}, eodmc {want}")
    set_control(browser, "field", "0")
    set_control(browser, "tool", "1")
    for (fx0, fy0), (fx1, fy1) in [((0.2, 0.3), (0.8, 0.6)), ((0.1, 0.9), (0.9, 0.15))]:
        browser.mouse("mousePressed", round(left + fx0 * width), round(top + fy0 * height), 1)
        browser.mouse("mouseMoved", round(left + fx1 * width), round(top + fy1 * height), 1)
        browser.mouse("mouseReleased", round(left + fx1 * width), round(top + fy1 * height), 0)
        seg = browser.eval("window.eodmViewer.segment()")
        want = native_segment(map_path, seg["a"], seg["b"], seg["radius"], metric)
        status = ["free", "collision", "outside"][seg["status"]]
        if status != want["status"]:
            failures.append(f"{shot_name} {metric} segment {seg['a']} -> {seg['b']}: the page says {status}, "
                            f"eodmc query {want['status']}")
        elif want["t"] and abs(seg["t"] - float(want["t"])) > 1e-9:
            failures.append(f"{shot_name} {metric} segment: the page's first contact {seg['t']}, eodmc {want['t']}")
        print(f"{shot_name} {metric}: dragged motion {status} (t {want['t'] or '-'}), as eodmc query --segments says")
    set_control(browser, "tool", "0")


failures = []


SHARED = os.environ.get("EODM_SHARED_DIR") or os.path.join(maps_dir, "..", "..", "shared")
PANDA = os.path.join(maps_dir, "samples", "vamp_panda_spherized.urdf")  # bundled, with its licence
ARM = {"joints": [0.3, -0.4, 0.0, -2.2, 0.0, 1.9, 0.7], "base": [32.0, 32.0, 0.0, 0.0, 0.0, 0.5], "units_per_metre": 20.0}  # yawed: --base takes roll, pitch, yaw


def check_arm(browser, map_path):
    """The arm at known joint values (set through the sliders): every sphere's status and
    distance as `eodmc query --robot` gives them (on a .eodm map: for an atlas, the single map of
    the same source, whose answers the atlas's are)."""
    for j, v in enumerate(ARM["joints"]):
        set_control(browser, f"joint-{j}", repr(v), "input")
    got = browser.eval("(() => { const r = window.eodmViewer.arm().result;"
                       " return {first: r.first, status: Array.from(r.status), spheres: Array.from(r.spheres)}; })()")
    out = subprocess.run([eodmc, "query", map_path, "--robot", PANDA, "--joints", ",".join(map(repr, ARM["joints"])),
                          "--base", ",".join(map(repr, ARM["base"])), "--units-per-metre", repr(ARM["units_per_metre"])],
                         capture_output=True, text=True, check=True)
    rows = [dict(zip(out.stdout.splitlines()[0].split(","), l.split(","))) for l in out.stdout.splitlines()[1:]]
    names = ["free", "collision", "outside"]
    for i, row in enumerate(rows):
        if names[got["status"][i]] != row["status"]:
            failures.append(f"arm sphere {i}: the page says {names[got['status'][i]]}, eodmc query {row['status']}")
        d, want = got["spheres"][5 * i + 4], float(row["distance"])
        if abs(d - want) > 1e-9 * max(1.0, abs(want)):
            failures.append(f"arm sphere {i}: the page's distance {d}, eodmc query {want}")
    hits = [i for i, row in enumerate(rows) if row["status"] != "free"]
    if got["first"] != (hits[0] if hits else -1):
        failures.append(f"arm: the page's first hit {got['first']}, eodmc query's {hits[:1]}")
    print(f"arm: {len(rows)} spheres, {len(hits)} not free, first hit {got['first']}")


def check_answers(browser, map_path, name, count=1500, box=None):
    """The module's answers at random spheres (uniform in the extent, or in box {lo, hi}, and half
    of them on the half-voxel grid, where the arithmetic is exact) against the native runtime's,
    `eodmc query MAP_OR_DIR --signed` and `--closest`: every status equal, every distance and
    signed distance within 1e-9 relative (the bit-for-bit ones counted)."""
    info = browser.eval("window.eodmViewer.info()")
    d, voxel = info["d"], info["voxel"]
    box = box or info
    rng = random.Random(7)
    points, radii = [], []
    for i in range(count):
        for a in range(d):
            lo, hi = box["lo"][a], box["hi"][a]
            x = rng.uniform(lo, hi)
            if i % 2:  # a voxel corner or centre
                x = min(hi, lo + round((x - lo) / voxel * 2) * voxel / 2)
            points.append(x)
        radii.append(rng.uniform(0, 4 * voxel))
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as q:
        for i in range(count):
            q.write(" ".join(repr(c) for c in points[d * i:d * i + d]) + f" {radii[i]!r}\n")
    for metric_index, metric in enumerate(["l1", "euclidean"]):
        # Infinite and NaN answers cross as text ("Infinity", "-Infinity", "NaN"), which float() reads.
        got = browser.eval(f"(async () => {{ const r = await window.eodmViewer.answers({json.dumps(points)}, {json.dumps(radii)},"
                           f" {metric_index}); const f = (v) => v.map((x) => (isFinite(x) ? x : String(x)));"
                           " return {distance: f(r.distance), signed: f(r.signed), status: r.status}; })()")
        got = {k: [float(x) for x in v] if k != "status" else v for k, v in got.items()}
        rows = {}
        for flag in ["--closest", "--signed"]:
            out = subprocess.run([eodmc, "query", map_path, "--in", q.name, "--metric", metric, flag],
                                 capture_output=True, text=True, check=True).stdout.splitlines()
            rows[flag] = [dict(zip(out[0].split(","), line.split(","))) for line in out[1:]]
        exact = {"distance": 0, "signed": 0}
        for i in range(count):
            for key, flag in [("distance", "--closest"), ("signed", "--signed")]:
                want, have = float(rows[flag][i]["distance"]), got[key][i]
                exact[key] += want == have
                if not (want == have or abs(have - want) <= 1e-9 * max(1.0, abs(want))):
                    failures.append(f"{name} {metric} at {points[d * i:d * i + d]}: the module's {key} is {have}, "
                                    f"eodmc query {want}")
            status = ["free", "collision", "outside"][got["status"][i]]
            if status != rows["--closest"][i]["status"]:
                failures.append(f"{name} {metric} at {points[d * i:d * i + d]} r {radii[i]}: the module says {status}, "
                                f"eodmc query {rows['--closest'][i]['status']}")
        inside = sum(1 for x in got["signed"] if x < 0)
        print(f"{name} {metric}: {count} random spheres ({inside} centres inside obstacles), every status as eodmc "
              f"query's; distances bit for bit {exact['distance']}, signed {exact['signed']} (the rest within 1e-9)")
    os.unlink(q.name)


def movingai_cells(path):
    """A MovingAI map's rows as its text lists them, first row first: True where the compiler
    blocks the cell (everything but '.', 'G' and 'S')."""
    lines = open(path, encoding="ascii").read().replace("\r", "").split("\n")
    height = int(next(l for l in lines if l.startswith("height")).split()[1])
    start = lines.index("map") + 1
    return [[c not in ".GS" for c in row] for row in lines[start:start + height]]


def check_orientation(browser, text_path, name):
    """The picture as drawn, read from the canvas cell by cell at each cell's centre, against the
    .map text with its first row on top (as `eodmc render` draws it): every cell black exactly
    where the text blocks it."""
    cells = movingai_cells(text_path)
    height, width = len(cells), len(cells[0])
    drawn = browser.eval(f"""(() => {{
        const c = document.getElementById('map'), px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        const rows = [];
        for (let r = 0; r < {height}; ++r) {{
          let row = '';
          for (let k = 0; k < {width}; ++k) {{
            const x = Math.floor((k + 0.5) / {width} * c.width), y = Math.floor((r + 0.5) / {height} * c.height);
            const i = 4 * (y * c.width + x);
            row += px[i] === 0 && px[i + 1] === 0 && px[i + 2] === 0 ? '@' : '.';
          }}
          rows.push(row);
        }}
        return rows;
      }})()""")
    agree = sum((drawn[r][k] == "@") == cells[r][k] for r in range(height) for k in range(width))
    flipped = sum((drawn[height - 1 - r][k] == "@") == cells[r][k] for r in range(height) for k in range(width))
    share = agree / (width * height)
    print(f"{name}: the canvas agrees with the .map text on {share:.3f} of its cells with its first row on top "
          f"({flipped / (width * height):.3f} upside down)")
    if agree != width * height:
        failures.append(f"{name}: the canvas agrees with the .map text (first row on top) on {share:.3f} of the cells")


def check_map(map_path, shot_name, workdir, robot=False, text_path=None, robot_map=None):
    """One `eodmc view` of map_path (a .eodm map or an atlas directory) in a fresh browser; the
    arm's answers are checked against robot_map (default map_path)."""
    args = [eodmc, "view", map_path, "--port", "0", "--web-dir", web_dir]
    if robot:
        args += ["--robot", PANDA, "--base", ",".join(map(repr, ARM["base"])), "--units-per-metre",
                 repr(ARM["units_per_metre"])]
    server = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    line = server.stdout.readline()
    url = line.split(" at ")[1].split(" ")[0]
    browser = Browser(os.path.join(workdir, "profile-" + shot_name))
    try:
        browser.call("Page.navigate", url=url)
        browser.wait_for("window.eodmViewer && window.eodmViewer.ready")
        if text_path:  # before any sphere is drawn over the map
            check_orientation(browser, text_path, shot_name)
        if browser.eval("window.eodmViewer.info().d") == 3:  # a slice through the rooms' walls
            set_control(browser, "slice-at", "140", "input")
        left, top = browser.eval("(() => { const r = document.getElementById('map').getBoundingClientRect();"
                                 " return [r.left, r.top]; })()")
        metrics = ["l1", "euclidean"]
        for metric_index, metric in enumerate(metrics):
            set_control(browser, "metric", metric_index)
            for fx, fy in [(0.23, 0.31), (0.5, 0.5), (0.71, 0.62), (0.125, 0.875)]:
                # A click at a point of the canvas and a drag of 9 pixels, as real mouse events.
                x = round(left + fx * browser.eval("document.getElementById('map').getBoundingClientRect().width"))
                y = round(top + fy * browser.eval("document.getElementById('map').getBoundingClientRect().height"))
                browser.mouse("mousePressed", x, y, 1)
                browser.mouse("mouseMoved", x + 9, y, 1)
                browser.mouse("mouseReleased", x + 9, y, 0)
                s = browser.eval("window.eodmViewer.sphere()")
                centre, radius = s["centre"], s["radius"]
                panel = browser.eval("({status: document.getElementById('status').textContent,"
                                     " distance: document.getElementById('distance').textContent,"
                                     " node: document.getElementById('node').textContent})")
                want = native(map_path, centre, radius, metric)
                got_d, want_d = float(panel["distance"]), float(want["distance"])
                if abs(got_d - want_d) > 1e-9 * max(1.0, abs(want_d)):
                    failures.append(f"{shot_name} {metric} at {centre}: the page says {got_d}, eodmc query {want_d}")
                if panel["status"] != want["status"]:
                    failures.append(f"{shot_name} {metric} at {centre} r {radius}: the page says {panel['status']}, "
                                    f"eodmc query {want['status']}")
            check_signed_and_segment(browser, map_path, shot_name, metric, left, top)
        if robot:
            browser.wait_for("window.eodmViewer.arm() && window.eodmViewer.arm().result")
            check_arm(browser, robot_map or map_path)
        if os.path.isdir(map_path):
            tiles = browser.eval("window.eodmViewer.info().tiles")
            if not tiles:
                failures.append(f"{shot_name}: the page did not open {map_path} as an atlas")
            check_answers(browser, map_path, shot_name)
        speed = browser.eval("document.getElementById('speed').textContent")
        print(f"{shot_name}: distance query {speed}")
        if shot_name.endswith(".png"):  # the docs' pictures; the grids read back are not kept
            png = browser.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)["data"]
            with open(os.path.join(shots, shot_name), "wb") as f:
                f.write(base64.b64decode(png))
        outside = [u for u in browser.requests if not (u.startswith("http://127.0.0.1:") or u.startswith("data:")
                                                      or u == "about:blank")]
        if outside:
            failures.append(f"{shot_name}: requests outside 127.0.0.1: {outside}")
        print(f"{shot_name}: {len(browser.requests)} requests, all to 127.0.0.1" if not outside else "")
    finally:
        browser.close()
        server.terminate()
        server.wait()


def check_damaged_atlas(atlas_dir, workdir):
    """A tile changed on disk after `eodmc view` checked it (the server serves the file's pages as
    they are now): the module's atlas refuses it when it maps the tiles, and the page says which."""
    server = subprocess.Popen([eodmc, "view", atlas_dir, "--port", "0", "--web-dir", web_dir], stdout=subprocess.PIPE, text=True)
    url = server.stdout.readline().split(" at ")[1].split(" ")[0]
    tiles = sorted(os.listdir(os.path.join(atlas_dir, "tiles")))
    with open(os.path.join(atlas_dir, "tiles", tiles[0]), "r+b") as f:  # the same size: only a byte differs
        f.seek(-1, os.SEEK_END)
        last = f.read(1)[0]
        f.seek(-1, os.SEEK_END)
        f.write(bytes([last ^ 0x5a]))
    browser = Browser(os.path.join(workdir, "profile-damaged"))
    try:
        browser.call("Page.navigate", url=url)
        browser.wait_for("window.eodmViewer && window.eodmViewer.ready")
        shown = browser.eval("document.getElementById('error').hidden ? '' : document.getElementById('error').textContent")
        if f"tiles/{tiles[0]}" not in shown or "content hash" not in shown or browser.eval("window.eodmViewer.info()"):
            failures.append(f"a tile damaged after eodmc view started: the page shows {shown!r}")
        print(f"a tile damaged after eodmc view checked it: the page says {shown!r}")
    finally:
        browser.close()
        server.terminate()
        server.wait()


def check_lazy_atlas(atlas_dir, cap, workdir):
    """An atlas larger than the page may hold (--max-page-memory cap): the page shows a part of it
    first and fetches only the tiles its view needs, holds at most cap bytes of tiles whatever it
    is asked, answers as eodmc query DIR in its view and across the whole extent, and shows all of
    it when zoomed out (a row at a time); a pan moves the view and the answers there are exact."""
    name = "lazy " + os.path.basename(atlas_dir)
    server = subprocess.Popen([eodmc, "view", atlas_dir, "--port", "0", "--web-dir", web_dir, "--max-page-memory", str(cap)],
                              stdout=subprocess.PIPE, text=True)
    url = server.stdout.readline().split(" at ")[1].split(" ")[0]
    browser = Browser(os.path.join(workdir, "profile-lazy"))
    tile_files = len(os.listdir(os.path.join(atlas_dir, "tiles")))

    def held_within_cap(when):
        held = browser.eval("window.eodmViewer.heldBytes()")
        if held > cap:
            failures.append(f"{name}: {when}, the page holds {held} bytes of tiles, more than the cap {cap}")
        error = browser.eval("document.getElementById('error').hidden ? '' : document.getElementById('error').textContent")
        if error:
            failures.append(f"{name}: {when}, the page says {error!r}")
        return held

    def fetched():
        return {u for u in browser.requests if "/atlas/tiles/" in u}

    try:
        browser.call("Page.navigate", url=url)
        browser.wait_for("window.eodmViewer && window.eodmViewer.ready")
        info, view = browser.eval("window.eodmViewer.info()"), browser.eval("window.eodmViewer.view()")
        first = len(fetched())
        print(f"{name}: first view {view['lo'][:info['d']]}..{view['hi'][:info['d']]} of the extent "
              f"{info['lo'][:info['d']]}..{info['hi'][:info['d']]}: {first} of {tile_files} tile files fetched, "
              f"{held_within_cap('first')} bytes held (cap {cap})")
        if not all(view["hi"][a] - view["lo"][a] < info["hi"][a] - info["lo"][a] for a in range(2)):
            failures.append(f"{name}: the first view {view} is the whole extent, though its tiles exceed the cap")
        if first >= tile_files:
            failures.append(f"{name}: the first view fetched every tile file ({first})")
        check_answers(browser, atlas_dir, name + " (view)", 600, box=view)
        held_within_cap("after answers in the view")
        check_answers(browser, atlas_dir, name + " (extent)", 600)
        held_within_cap("after answers across the extent")
        # A pan by a quarter of the picture to the left: the view moves right by a quarter.
        rect = browser.eval("(() => { const r = document.getElementById('map').getBoundingClientRect();"
                            " return [r.left, r.top, r.width, r.height]; })()")
        set_control(browser, "tool", "2")
        cx, cy = round(rect[0] + rect[2] / 2), round(rect[1] + rect[3] / 2)
        browser.mouse("mousePressed", cx, cy, 1)
        browser.mouse("mouseMoved", cx - round(rect[2] / 4), cy, 1)
        browser.mouse("mouseReleased", cx - round(rect[2] / 4), cy, 0)
        moved = browser.eval("window.eodmViewer.view()")
        if not moved["lo"][0] > view["lo"][0]:
            failures.append(f"{name}: a pan left by a quarter of the picture moved the view from {view} to {moved}")
        held_within_cap("after the pan")
        set_control(browser, "tool", "0")
        for metric_index, metric in enumerate(["l1", "euclidean"]):
            set_control(browser, "metric", metric_index)
            for fx, fy in [(0.2, 0.3), (0.8, 0.7)]:
                x, y = round(rect[0] + fx * rect[2]), round(rect[1] + fy * rect[3])
                browser.mouse("mousePressed", x, y, 1)
                browser.mouse("mouseMoved", x + 5, y, 1)
                browser.mouse("mouseReleased", x + 5, y, 0)
                s = browser.eval("window.eodmViewer.sphere()")
                got = browser.eval("document.getElementById('distance').textContent")
                want = native(atlas_dir, s["centre"], s["radius"], metric)["distance"]
                if abs(float(got) - float(want)) > 1e-9 * max(1.0, abs(float(want))):
                    failures.append(f"{name} {metric} at {s['centre']} after the pan: the page says {got}, eodmc query {want}")
        # Zoomed out with the wheel over the picture until it shows the whole extent.
        for _ in range(40):
            browser.call("Input.dispatchMouseEvent", type="mouseWheel", x=cx, y=cy, deltaX=0, deltaY=120)
            browser.settle()
            v = browser.eval("window.eodmViewer.view()")
            if all(v["hi"][a] - v["lo"][a] >= info["hi"][a] - info["lo"][a] for a in range(2)):
                break
        else:
            failures.append(f"{name}: 40 turns of the wheel did not zoom out to the whole extent: {v}")
        print(f"{name}: zoomed out to {v['lo'][:info['d']]}..{v['hi'][:info['d']]}: {len(fetched())} tile requests in all, "
              f"{held_within_cap('zoomed out')} bytes held")
        if shots:
            png = browser.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)["data"]
            with open(os.path.join(shots, "viewer_atlas_lazy.png"), "wb") as f:
                f.write(base64.b64decode(png))
    finally:
        browser.close()
        server.terminate()
        server.wait()


with tempfile.TemporaryDirectory(ignore_cleanup_errors=True) as work:
    maze = os.path.join(work, "maze-128.eodm")
    rooms = os.path.join(work, "rooms-64.eodm")
    subprocess.run([eodmc, "build", os.path.join(maps_dir, "maze-128.lin"), "-o", maze, "-q"], check=True)
    subprocess.run([eodmc, "build", os.path.join(maps_dir, "rooms-64.lin"), "-o", rooms, "-q"], check=True)
    os.makedirs(shots, exist_ok=True)
    check_map(maze, "viewer_2d.png", work)
    # Which way up a MovingAI grid is drawn: a small lopsided one written here (no two rows nor
    # columns alike, so a flip or a mirror shows), and a real city map when the shared maps are there.
    grid_rows = ["".join("@" if (x * 7 + y * y * 3 + x * y) % 5 == 0 or (y < 3 and x < 10) else "TGS."[(x + y) % 4]
                         for x in range(37)) for y in range(23)]
    lopsided = os.path.join(work, "lopsided.map")
    with open(lopsided, "w") as f:
        f.write(f"type octile\nheight {len(grid_rows)}\nwidth {len(grid_rows[0])}\nmap\n" + "\n".join(grid_rows) + "\n")
    grids = [lopsided]
    city = os.path.normpath(os.path.join(SHARED, "maps", "movingai", "Berlin_0_256.map"))
    if os.path.exists(city):
        grids.append(city)
    else:
        print(f"{city} is absent (the shared maps): only the written grid is read back")
    for grid in grids:
        compiled = os.path.join(work, os.path.basename(grid) + ".eodm")
        subprocess.run([eodmc, "build", grid, "-o", compiled, "-q"], check=True)
        check_map(compiled, os.path.basename(grid), work, text_path=grid)
    check_map(rooms, "viewer_3d.png", work, robot=True)
    # The same as atlases: maze-128 in 16 tiles, rooms-64 in 64 (each with the arm), the lopsided
    # grid in 15, read back as its .map text.
    for source, atlas, tile, halo in [("maze-128.lin", "maze-128.atlas", "32", "2"), ("rooms-64.lin", "rooms-64.atlas", "16", "2"),
                                      (lopsided, "lopsided.atlas", "8", "1")]:
        subprocess.run([eodmc, "atlas", "build", os.path.join(maps_dir, source), "-o", os.path.join(work, atlas),
                        "--tile-size", tile, "--halo", halo, "-q"], check=True)
    check_map(os.path.join(work, "maze-128.atlas"), "viewer_atlas_2d.png", work)
    check_map(os.path.join(work, "lopsided.atlas"), "lopsided.atlas", work, text_path=lopsided)
    check_map(os.path.join(work, "rooms-64.atlas"), "viewer_atlas_3d.png", work, robot=True, robot_map=rooms)
    check_damaged_atlas(os.path.join(work, "maze-128.atlas"), work)
    # maze-128 in 256 tiles of 8 voxels (355 KiB of tiles), the page holding at most 80 KiB of them.
    subprocess.run([eodmc, "atlas", "build", os.path.join(maps_dir, "maze-128.lin"), "-o", os.path.join(work, "maze-8.atlas"),
                    "--tile-size", "8", "--halo", "2", "-q"], check=True)
    check_lazy_atlas(os.path.join(work, "maze-8.atlas"), 80 * 1024, work)

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
