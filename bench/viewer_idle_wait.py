#!/usr/bin/env python3
"""The next client's wait at `eodmc view` while idle connections are open (docs/cli.md, "eodmc view").

    python3 bench/viewer_idle_wait.py EODMC [--idle 20] [--runs 11]

Builds maps/maze-128.lin with EODMC, serves it with `eodmc view --port 0` from a folder of
stand-in page files (the server does not look inside them), and, in each run, opens IDLE
connections that send nothing, then times a GET / on one more connection, from connecting to
the last byte of the answer. Prints each run's wait and the median. Each wait is bounded by
200 s (a server that serves one connection at a time makes it about 5 s per idle connection).
"""
import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("eodmc")
parser.add_argument("--idle", type=int, default=20)
parser.add_argument("--runs", type=int, default=11)
args = parser.parse_args()
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

with tempfile.TemporaryDirectory() as work:
    web = os.path.join(work, "web")
    os.mkdir(web)
    for name in ["index.html", "viewer.js", "viewer.css", "orbit_view.js", "eodm_wasm.js", "eodm_wasm.wasm"]:
        with open(os.path.join(web, name), "w") as f:
            f.write(f"stand-in for {name}\n")
    map_path = os.path.join(work, "maze-128.eodm")
    subprocess.run([args.eodmc, "build", os.path.join(root, "maps", "maze-128.lin"), "-o", map_path, "-q"], check=True)
    server = subprocess.Popen([args.eodmc, "view", map_path, "--port", "0", "--web-dir", web, "--points", "1000"],
                              stdout=subprocess.PIPE, text=True)
    try:
        port = int(server.stdout.readline().split("127.0.0.1:")[1].split("/")[0])
        waits = []
        for run in range(args.runs):
            idle = [socket.create_connection(("127.0.0.1", port), timeout=10) for _ in range(args.idle)]
            start = time.monotonic()
            with socket.create_connection(("127.0.0.1", port), timeout=200) as s:
                s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n\r\n" % port)
                answer = b""
                while chunk := s.recv(65536):
                    answer += chunk
            waits.append(time.monotonic() - start)
            for c in idle:
                c.close()
            status = answer.split(b"\r\n")[0].decode(errors="replace")
            print(f"run {run + 1}: {waits[-1] * 1e3:.3f} ms with {args.idle} idle connections open ({status})")
            if not status.startswith("HTTP/1.1 200"):
                sys.exit(f"viewer_idle_wait: the request was not answered with 200: {status!r}")
        print(f"median {statistics.median(waits) * 1e3:.3f} ms, from {min(waits) * 1e3:.3f} to {max(waits) * 1e3:.3f} ms"
              f" over {len(waits)} runs")
    finally:
        server.terminate()
        server.wait()
