#!/usr/bin/env python3
"""CHOMP-style trajectory optimization on a shared scan, with the signed distance field and with
an unsigned one, for a sphere robot and for the Panda's collision spheres (docs/optimization.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/chomp_optimizer.py \\
        ../shared/maps/octomap/fr_078_tidyup.bt --seeds 20 --plot docs/images/optimization.png

Every run starts from the straight line between a start and a goal that lie on either side of an
obstacle, picked from the seed; success is an exact collision check of the final trajectory. The
script prints a Markdown table of success rates, iterations and wall time."""
import argparse
import os
import sys
import tempfile
import time

import numpy as np

import eodm

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chomp  # noqa: E402  (the optimizer, next to this script)


def planar_detour(m, a, b, radius, cell=0.05, pad=1.0):
    """The shortest free path for the sphere from a to b in the horizontal plane through them
    (8-connected cells of `cell`, a cell free when its centre is clear by radius + cell, within
    `pad` of the segment's box), over the straight distance; inf when there is none."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra
    lo = np.minimum(a[:2], b[:2]) - pad
    hi = np.maximum(a[:2], b[:2]) + pad
    xs, ys = np.arange(lo[0], hi[0], cell), np.arange(lo[1], hi[1], cell)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    sd = m.signed_distance(np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, a[2])], 1), metric="euclidean")
    free = (sd > radius + cell).reshape(gx.shape)
    nx, ny = free.shape
    idx = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, weights = [], [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        here = idx[:nx - dx, max(0, -dy):ny - max(0, dy)]
        there = idx[dx:, max(0, dy):ny - max(0, -dy) if dy < 0 else ny][:, :here.shape[1]]
        ok = free.ravel()[here.ravel()] & free.ravel()[there.ravel()]
        rows.append(here.ravel()[ok])
        cols.append(there.ravel()[ok])
        weights.append(np.full(int(ok.sum()), cell * np.hypot(dx, dy)))
    graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(nx * ny, nx * ny)).tocsr()
    cell_of = lambda p: idx[int((p[0] - lo[0]) / cell), int((p[1] - lo[1]) / cell)]
    length = dijkstra(graph, directed=False, indices=cell_of(a))[cell_of(b)]
    return length / np.linalg.norm(b[:2] - a[:2])


def sphere_problem(m, seed, radius, height, eps, max_detour):
    """A start and a goal at the given height, drawn from the seed: 1.5 to 4 m apart, both clear of
    obstacles by radius + eps, the straight line between them entering one obstacle (it crosses
    into the radius-grown obstacles once) at least 0.1 m deep, and a free planar path no longer
    than max_detour times the straight line (a local optimizer bends the line; a start and goal
    that only a long detour joins are a global planner's problem)."""
    lo, hi = np.array(m.extent[0]), np.array(m.extent[1])
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, 200)[:, None]
    for _ in range(100000):
        a = np.array([*rng.uniform(lo[:2], hi[:2]), height])
        b = np.array([*rng.uniform(lo[:2], hi[:2]), height])
        if not 1.5 < np.linalg.norm(b - a) < 4.0:
            continue
        if np.nan_to_num(m.signed_distance(np.stack([a, b]), metric="euclidean"), nan=-1).min() < radius + eps:
            continue
        sd = m.signed_distance(a + s * (b - a), metric="euclidean")
        entries = np.count_nonzero(np.diff((sd < radius).astype(int)) == 1)
        if np.nanmin(sd) > -0.1 or entries != 1:
            continue
        if planar_detour(m, a, b, radius) <= max_detour:
            return a, b
    raise RuntimeError(f"seed {seed}: no start and goal found")


def panda_base(m, near, clearance=0.3):
    """The point of the horizontal slice through `near` whose clearance is `clearance` (within
    2 cm), nearest to `near`: the arm stands beside the obstacle there, within its reach."""
    xs = np.arange(near[0] - 2, near[0] + 2, 0.02)
    ys = np.arange(near[1] - 2, near[1] + 2, 0.02)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, near[2])], 1)
    sd = m.signed_distance(pts, metric="euclidean")
    ok = np.abs(sd - clearance) < 0.02
    return pts[ok][np.argmin(np.linalg.norm(pts[ok] - near, axis=1))]


def robot_clearance(m, body, q):
    """The least sphere clearance (signed distance of the centre minus the radius) of each
    configuration (m, dof); -1 for a sphere outside the map."""
    c = body.centres(q)
    d = m.signed_distance(c.reshape(-1, 3), metric="euclidean").reshape(c.shape[:2])
    return np.nan_to_num(d - body.radii, nan=-1.0).min(axis=1)


def panda_problem(m, body, seed, margin=0.03, depth=0.1):
    """Two configurations drawn uniformly within the joint limits from the seed, each clear of
    obstacles by `margin`, whose straight joint-space line drives some sphere `depth` into one."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, 60)[:, None]
    for _ in range(100000):
        q = rng.uniform(body.lower, body.upper, (2, len(body.lower)))
        if robot_clearance(m, body, q).min() < margin:
            continue
        if robot_clearance(m, body, q[0] + s * (q[1] - q[0])).min() < -depth:
            return q[0], q[1]
    raise RuntimeError(f"seed {seed}: no start and goal found")


def summarize(name, field, results):
    ok = [r for r in results if r.success]
    its = [r.iterations for r in ok]
    secs = [r.seconds for r in results]
    return (f"| {name} | {field} | {len(ok)} / {len(results)} | "
            f"{np.median(its) if its else float('nan'):.0f} | {np.median(secs):.2f} | {np.sum(secs):.1f} |")


def plot(path, m, sphere_case, panda_case):
    """The slice of the signed distance at the start's height with the straight line and both
    results over it (their xy projection: the paths are 3D), for the sphere robot and for the
    Panda's hand (its last sphere), and the sphere's height along its paths, which shows where it
    went over an obstacle rather than round it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [c for c in (sphere_case, panda_case) if c is not None]
    count = len(panels) + (sphere_case is not None)
    fig, axes = plt.subplots(1, count, figsize=(6.2 * count, 5.6), squeeze=False)
    axes = list(axes[0])
    for ax, (title, lines, z) in zip([axes[0], axes[-1]] if count == 3 else axes, panels):
        every = np.concatenate([l for l, _, _ in lines])
        lo, hi = every[:, :2].min(axis=0) - 0.6, every[:, :2].max(axis=0) + 0.6
        xs, ys = np.arange(lo[0], hi[0], 0.02), np.arange(lo[1], hi[1], 0.02)
        gx, gy = np.meshgrid(xs, ys)
        sd = m.signed_distance(np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)], 1),
                               metric="euclidean").reshape(gx.shape)
        image = ax.imshow(np.clip(sd, -0.4, 0.4), origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]),
                          cmap="RdBu", vmin=-0.4, vmax=0.4)
        ax.contour(gx, gy, sd, levels=[0.0], colors="black", linewidths=0.8)
        for line, style, label in lines:
            ax.plot(line[:, 0], line[:, 1], style, label=label, markersize=3, linewidth=1.6)
        ax.plot(*lines[0][0][0, :2], "ko", markersize=7)
        ax.plot(*lines[0][0][-1, :2], "k*", markersize=11)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
        ax.legend(fontsize=8, loc="best")
        fig.colorbar(image, ax=ax, shrink=0.8, label=f"signed distance at z = {z:.2f} m (m), clipped to ±0.4")
    if sphere_case is not None:
        ax = axes[1]
        for line, style, label in sphere_case[1]:
            arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
            ax.plot(arc / arc[-1], line[:, 2], style, label=label, markersize=3, linewidth=1.6)
        ax.set_title("the sphere's height along each path", fontsize=10)
        ax.set_xlabel("fraction of the path's length")
        ax.set_ylabel("z (m)")
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    shared = os.path.join(here, "..", "..", "..", "shared", "maps")
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scan", nargs="?", default=os.path.join(shared, "octomap", "fr_078_tidyup.bt"))
    ap.add_argument("--urdf", default=os.path.join(shared, "robots", "vamp_panda_spherized.urdf"))
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--robots", default="sphere,panda", help="sphere, panda or both (comma-separated)")
    ap.add_argument("--radius", type=float, default=0.1, help="the sphere robot's radius (m)")
    ap.add_argument("--height", type=float, default=0.65, help="the height of start, goal and Panda base (m)")
    ap.add_argument("--max-detour", type=float, default=1.3,
                    help="sphere problems only where a planar free path at most this times the line exists")
    ap.add_argument("--base-near", default="-4.0,-2.2", help="x,y: the Panda stands 0.3 m from the obstacle nearest this")
    ap.add_argument("--no-cspace", action="store_true",
                    help="steer the sphere by the scan's own field, not its configuration-space map")
    ap.add_argument("--kick", type=float, default=None,
                    help="the random displacement when the descent stalls (m for the sphere, rad for the Panda); 0: pure CHOMP")
    ap.add_argument("--plot", metavar="OUT.png")
    ap.add_argument("--scratch", help="where the compiled map goes (default: a temporary directory)")
    args = ap.parse_args()
    robots = args.robots.split(",")

    with tempfile.TemporaryDirectory() as tmp:
        compiled = os.path.join(args.scratch or tmp, os.path.basename(args.scan) + ".eodm")
        t = time.perf_counter()
        # Unknown space is an obstacle: what a planner must assume, and it gives the scan's
        # furniture solid interiors, which is where a signed field differs from an unsigned one.
        eodm.build(args.scan, compiled, unknown="occupied")
        m = eodm.Map.open(compiled)
        print(f"compiled {os.path.basename(args.scan)} (unknown space occupied) in {time.perf_counter() - t:.1f} s")
        rows, sphere_case, panda_case = [], None, None
        # Kicks: CHOMP stalls where it crosses a wall head on, so a stalled descent is shaken by
        # a smooth random displacement drawn from the seed (the same for both fields).
        sphere_kick = 0.6 if args.kick is None else args.kick
        panda_kick = 0.5 if args.kick is None else args.kick
        options = chomp.Options(kick=sphere_kick, max_iterations=800)

        if "sphere" in robots:
            cspace = None
            if not args.no_cspace:
                t = time.perf_counter()
                cspace = chomp.configuration_space_map(m, args.radius, compiled + ".cspace.lin", compiled + ".cspace.eodm")
                print(f"configuration space of the r = {args.radius} m sphere compiled in {time.perf_counter() - t:.1f} s")
            results = {True: [], False: []}
            for seed in range(args.seeds):
                a, b = sphere_problem(m, seed, args.radius, args.height, options.eps, args.max_detour)
                options.seed = seed
                for signed in (True, False):
                    results[signed].append(chomp.optimize_sphere(m, a, b, args.radius, signed, options=options, cspace=cspace))
                s, u = results[True][-1], results[False][-1]
                print(f"sphere seed {seed:2d}: signed {'free' if s.success else 'COLLIDES'} ({s.iterations} it), "
                      f"unsigned {'free' if u.success else 'COLLIDES'} ({u.iterations} it)", flush=True)
                if sphere_case is None or (s.success and not u.success and not sphere_case[3]):
                    line = np.stack([a, b])
                    sphere_case = (f"sphere robot r = {args.radius} m (xy of its 3D path), seed {seed}",
                                   [(line, "k--", "straight line (start)"),
                                    (s.trajectory, "g.-", f"signed: {'free' if s.success else 'collides'}"),
                                    (u.trajectory, "m.-", f"unsigned: {'free' if u.success else 'collides'}")],
                                   args.height, s.success and not u.success)
            rows += [summarize(f"sphere r = {args.radius} m", "signed", results[True]),
                     summarize(f"sphere r = {args.radius} m", "unsigned", results[False])]

        if "panda" in robots:
            robot = eodm.Robot.from_urdf(args.urdf)
            near = np.array([*map(float, args.base_near.split(",")), args.height])
            body = chomp.SphereRobot(robot, panda_base(m, near))
            print(f"panda base at {np.round(body.base, 2)}")
            results = {True: [], False: []}
            panda_options = chomp.Options(max_step=0.03, max_iterations=400, kick=panda_kick)
            for seed in range(args.seeds):
                qa, qb = panda_problem(m, body, seed)
                panda_options.seed = seed
                for signed in (True, False):
                    results[signed].append(chomp.optimize_robot(m, body, qa, qb, signed, options=panda_options))
                s, u = results[True][-1], results[False][-1]
                print(f"panda seed {seed:2d}: signed {'free' if s.success else 'COLLIDES'} ({s.iterations} it), "
                      f"unsigned {'free' if u.success else 'COLLIDES'} ({u.iterations} it)", flush=True)
                if panda_case is None or (s.success and not u.success and not panda_case[3]):
                    hand = lambda traj: body.centres(traj)[:, -1]
                    line = body.centres(np.vstack([qa, chomp.straight_line(qa, qb, 60), qb]))[:, -1]
                    panda_case = (f"Panda's hand sphere (xy of its 3D path), base at {np.round(body.base, 2)}, seed {seed}",
                                  [(line, "k--", "straight joint-space line (start)"),
                                   (hand(s.trajectory), "g.-", f"signed: {'free' if s.success else 'collides'}"),
                                   (hand(u.trajectory), "m.-", f"unsigned: {'free' if u.success else 'collides'}")],
                                  args.height, s.success and not u.success)
            rows += [summarize("Panda (59 spheres)", "signed", results[True]),
                     summarize("Panda (59 spheres)", "unsigned", results[False])]

        print()
        print("| robot | field | collision-free | median iterations (successes) | median time per run (s) | total (s) |")
        print("|---|---|---:|---:|---:|---:|")
        print("\n".join(rows))
        if args.plot:
            plot(args.plot, m, sphere_case and sphere_case[:3], panda_case and panda_case[:3])
            print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
