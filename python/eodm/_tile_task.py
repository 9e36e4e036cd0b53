"""The Dask task of eodm.atlas.build: one `eodmc atlas build-tile PLAN I` (docs/atlas.md, "Dask").

This module imports nothing of eodm, and eodm.atlas ships it to the workers by value
(cloudpickle.register_pickle_by_value): a worker needs eodmc and python3-distributed, not this
package. build-tile is idempotent and atomic (a temporary and a rename), so a task run twice, or
again after its worker died, writes the same files.
"""
import subprocess


def build_tile(command, plan, tile, extra):
    """Runs `COMMAND atlas build-tile PLAN TILE EXTRA... -q`; returns TILE, or raises RuntimeError
    naming the tile and eodmc's message."""
    done = subprocess.run([*command, "atlas", "build-tile", plan, str(tile), *extra, "-q"],
                          stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          errors="replace")
    if done.returncode != 0:
        message = (done.stderr.strip() or done.stdout.strip() or
                   (f"killed by signal {-done.returncode}" if done.returncode < 0 else f"exit status {done.returncode}"))
        raise RuntimeError(f"tile {tile} of {plan}: {message}")
    return tile
