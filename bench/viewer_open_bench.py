#!/usr/bin/env python3
"""How long the viewer takes to open a map or an atlas, and what it holds then (docs/viewer.md,
"An atlas").

    python3 bench/viewer_open_bench.py EODMC WEB_DIR MAP_OR_ATLAS [--max-page-memory SIZE] [--runs 3]

Each run starts `eodmc view` (with --max-page-memory for an atlas) and a fresh headless Chromium,
and times, from the navigation: the first picture (the page's first draw, with the tiles it
fetched for it) and the page being ready (the timing batch over eodmc view's points done too).
Prints per run: the server's start-up, both times with the tile files fetched by then, and the
bytes of tiles the page holds; then the medians.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "viewer"))
from browser import CHROMIUM, Browser, websocket  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("eodmc")
parser.add_argument("web_dir")
parser.add_argument("map")
parser.add_argument("--max-page-memory")
parser.add_argument("--runs", type=int, default=3)
args = parser.parse_args()
if websocket is None or not CHROMIUM:
    sys.exit("viewer_open_bench: needs Chromium and python3-websocket (Debian: chromium, python3-websocket)")

rows = []
for run in range(args.runs):
    extra = ["--max-page-memory", args.max_page_memory] if args.max_page_memory else []
    start = time.time()
    server = subprocess.Popen([args.eodmc, "view", args.map, "--port", "0", "--web-dir", args.web_dir] + extra,
                              stdout=subprocess.PIPE, text=True)
    url = server.stdout.readline().split(" at ")[1].split(" ")[0]
    up = time.time() - start
    with tempfile.TemporaryDirectory() as profile:
        browser = Browser(profile)
        try:
            browser.call("Page.navigate", url=url)
            shown = time.time()
            # The first picture: the timing line is written after it, ready after that.
            browser.wait_for("(() => { const e = document.getElementById('leaves'); return e && e.textContent !== '-'; })()", 600)
            first = time.time() - shown
            first_tiles = len({u for u in browser.requests if "/atlas/tiles/" in u})
            browser.wait_for("window.eodmViewer && window.eodmViewer.ready", 600)
            ready = time.time() - shown
            held = browser.eval("window.eodmViewer.heldBytes()")
            tiles = len({u for u in browser.requests if "/atlas/tiles/" in u})
        finally:
            browser.close()
            server.terminate()
            server.wait()
    rows.append((up, first, ready, first_tiles, tiles, held))
    print(f"run {run + 1}: server up {up:.2f} s, first picture {first:.2f} s ({first_tiles} tile files), ready {ready:.2f} s "
          f"({tiles} tile files), {held / 1048576:.1f} MiB of tiles held")
median = [statistics.median(r[k] for r in rows) for k in range(6)]
print(f"median: server up {median[0]:.2f} s, first picture {median[1]:.2f} s ({median[3]:.0f} tile files), "
      f"ready {median[2]:.2f} s ({median[4]:.0f} tile files), {median[5] / 1048576:.1f} MiB held")
