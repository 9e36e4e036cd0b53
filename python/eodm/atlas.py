"""eodm.atlas.build: an atlas of point clouds built a tile at a time on Dask (docs/atlas.md, "Dask").

    import eodm
    eodm.atlas.build(["a.pcd", "b.pcd"], "city.atlas", tile_size=25.6, halo=1, resolution=0.1)
    eodm.atlas.build(clouds, "/shared/city.atlas", client=distributed.Client("tcp://head:8786"), ...)

It runs eodmc's three planned-build steps: `eodmc atlas plan` once, here; one Dask task per tile,
`eodmc atlas build-tile PLAN I` (python/eodm/_tile_task.py); `eodmc atlas commit PLAN OUT` here,
which checks every tile's content hash before it writes the manifest. Distributed is imported
only when build() runs, so `import eodm` does not need it.
"""
import multiprocessing
import os
import re
import shutil
import subprocess
import tempfile
import uuid
from pathlib import Path

from ._eodm import Error
from . import _tile_task

# Options whose several numbers are separate words on eodmc's command line (--bbox XMIN ... ZMAX);
# every other list is one word X,Y[,Z] (--origin, --sensor-origin).
_SEPARATE_WORDS = {"bbox"}
# Options that build-tile takes too (the plan's other options are recorded in the plan).
_TILE_OPTIONS = {"max_memory", "threads"}
# Arguments build() sets itself.
_RESERVED = {"output", "o", "quiet", "q", "plan", "dir"}


def find_eodmc():
    """The eodmc that belongs to this package: $EODMC, else the build tree's
    (build/python/eodm -> build/compiler/eodmc), else the install prefix's
    (P/lib/python3.X/dist-packages/eodm -> P/bin/eodmc), else eodmc on PATH."""
    env = os.environ.get("EODMC")
    if env:
        return env
    here = Path(__file__).resolve().parent
    for candidate in (here.parents[1] / "compiler" / "eodmc", here.parents[3] / "bin" / "eodmc"):
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    found = shutil.which("eodmc")
    if found:
        return found
    raise Error("eodm.atlas.build: cannot find eodmc (not $EODMC, not beside the eodm package, not on PATH); "
                "pass eodmc='/path/to/eodmc'")


def _word(value):
    if isinstance(value, float):
        return repr(value)  # the shortest text that reads back as the same double
    return str(value)


def _flags(options):
    """eodmc's flags for keyword options: tile_size=12.8 -> --tile-size 12.8, True -> a bare flag,
    False or None -> nothing, a list -> X,Y,Z (or separate words for --bbox)."""
    args = []
    for key, value in options.items():
        if "-" in key or key in _RESERVED:
            raise TypeError(f"eodm.atlas.build() got an unexpected option '{key}'")
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            words = [_word(v) for v in value]
            args += [flag, *words] if key in _SEPARATE_WORDS else [flag, ",".join(words)]
        else:
            args += [flag, _word(value)]
    return args


def _run(command, step):
    done = subprocess.run(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          errors="replace")
    if done.returncode != 0:
        message = done.stderr.strip() or done.stdout.strip() or f"exit status {done.returncode}"
        raise Error(f"eodm.atlas.build: {step}: {message}")
    return done.stdout


def plan_tile_count(plan):
    """The number of tiles of a plan (its plan.txt line `tiles N`)."""
    with open(Path(plan) / "plan.txt", encoding="utf-8", errors="replace") as f:
        for line in f:
            words = line.split()
            if len(words) >= 2 and words[0] == "tiles":
                return int(words[1])
    raise Error(f"eodm.atlas.build: {plan}/plan.txt names no tile count")


def _distributed():
    try:
        import distributed
    except ImportError as e:
        raise ImportError(f"eodm.atlas.build needs Dask's distributed (Debian: python3-distributed): {e}") from e
    return distributed


def _run_tiles(client, command, plan, count, extra, retries):
    """One task per tile on the client, waited for together; the first failed tile (in index
    order) raised as eodm.Error naming it. A worker lost mid-task makes the scheduler run its task
    again elsewhere (up to distributed.scheduler.allowed-failures times); retries= reruns a task
    that failed."""
    distributed = _distributed()
    import cloudpickle  # a dependency of distributed

    cloudpickle.register_pickle_by_value(_tile_task)  # workers need eodmc, not the eodm package
    build_id = uuid.uuid4().hex[:12]  # keys of this build alone: a client may run several
    futures = client.map(_tile_task.build_tile, [command] * count, [plan] * count, range(count), [extra] * count,
                         key=[f"eodm-atlas-tile-{build_id}-{i}" for i in range(count)],
                         pure=False, retries=retries)
    try:
        distributed.wait(futures)
        for i, future in enumerate(futures):
            if future.status != "finished":
                try:
                    future.result()
                except Exception as e:
                    raise Error(f"eodm.atlas.build: {e}" if f"tile {i} " in str(e) else
                                f"eodm.atlas.build: tile {i} of {plan}: {type(e).__name__}: {e}") from e
                raise Error(f"eodm.atlas.build: tile {i} of {plan}: its task ended {future.status}")
    finally:
        client.cancel(futures)


_SUMMARY = re.compile(r"generation (\d+), (\d+) tiles, (\d+) files \((\d+) new\), (\d+) bytes")


def build(sources, out, client=None, *, plan=None, eodmc=None, retries=2, n_workers=None, **options):
    """Builds the atlas OUT from point clouds (.pcd) as `eodmc atlas build SOURCES -o OUT` with the
    same options does, byte for byte, its tiles as Dask tasks.

    sources: a path or a list of paths. options: `eodmc atlas plan`'s with underscores
    (tile_size, required; halo, resolution, min_points, margin, bbox, unknown, max_memory, ...;
    max_memory also caps each build-tile), and threads, each build-tile's encoding threads (default
    1: one task a worker thread). client: a distributed.Client; without one, a
    LocalCluster of n_workers processes (default: the CPU count, at most the tiles) of one thread
    on 127.0.0.1 is made and closed. plan: where the plan directory is made and kept (must not
    exist); by default a temporary beside OUT, removed after, also on failure. With a cluster both
    must be on a file system every worker sees. eodmc: its path, or a command prefix list
    (default find_eodmc()), the same on every worker. retries: how many times a failed task is run
    again. Returns the commit's summary as a dict; raises eodm.Error naming the step (or the tile)
    and eodmc's message."""
    if client is None and getattr(multiprocessing.current_process(), "_inheriting", False):
        # A LocalCluster's worker process starts by importing the script that made it (spawn): a
        # call at the script's top level would plan again and start a cluster of its own there.
        raise Error("eodm.atlas.build: called while a new process imports the script that started it; put the "
                    "call under `if __name__ == \"__main__\":` (a LocalCluster's workers start so)")
    if "tile_size" not in options:
        raise TypeError("eodm.atlas.build() needs tile_size=")
    if isinstance(sources, (str, os.PathLike)):
        sources = [sources]
    sources = [os.path.abspath(os.fspath(s)) for s in sources]
    if not sources:
        raise ValueError("eodm.atlas.build() needs at least one source")
    out = os.path.abspath(os.fspath(out))
    command = [eodmc] if isinstance(eodmc, (str, os.PathLike)) else list(eodmc) if eodmc else [find_eodmc()]
    command = [os.fspath(c) for c in command]
    if os.sep in command[0]:
        command[0] = os.path.abspath(command[0])  # a worker's working directory is not ours
    plan_flags = _flags({k: v for k, v in options.items() if k != "threads"})
    # One encoding thread a task by default: a worker runs one task a thread, so a tile that took
    # every core would make two workers no faster than one.
    tile_flags = _flags({"threads": 1, **{k: v for k, v in options.items() if k in _TILE_OPTIONS}})

    scratch = None
    if plan is None:
        parent = os.path.dirname(out)
        if not os.path.isdir(parent):
            raise Error(f"eodm.atlas.build: {out}: its directory {parent} does not exist")
        scratch = tempfile.mkdtemp(prefix=f".{os.path.basename(out)}.plan.", dir=parent)
        plan = os.path.join(scratch, "plan")
    plan = os.path.abspath(os.fspath(plan))
    try:
        _run([*command, "atlas", "plan", *sources, "-o", plan, *plan_flags, "-q"], "eodmc atlas plan")
        count = plan_tile_count(plan)
        if client is not None:
            _run_tiles(client, command, plan, count, tile_flags, retries)
        else:
            distributed = _distributed()
            workers = max(1, min(n_workers or os.cpu_count() or 1, count))
            # The scheduler's HTTP server on a free port: the default 8787 may be another cluster's.
            with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                          dashboard_address="127.0.0.1:0") as cluster, distributed.Client(cluster) as local:
                _run_tiles(local, command, plan, count, tile_flags, retries)
        summary = _run([*command, "atlas", "commit", plan, out], "eodmc atlas commit")
    finally:
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
    result = {"tiles": count, "out": out}
    m = _SUMMARY.search(summary)
    if m:
        result.update(generation=int(m[1]), files=int(m[3]), new_files=int(m[4]), bytes=int(m[5]))
    return result
