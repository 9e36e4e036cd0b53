"""CHOMP-style trajectory optimization against an eodm map (docs/optimization.md).

A trajectory is a fixed start, a fixed goal and n free waypoints between them. Its cost is a
smoothness term (the sum of squared finite-difference velocities) plus an obstacle term (CHOMP's
smooth hinge of each sphere's clearance, the distance from its centre minus its radius). Each step
is CHOMP's covariant gradient step: the Euclidean gradient multiplied by the inverse of the
smoothness metric A, so that a push on a few waypoints bends the whole trajectory smoothly.

The obstacle term sees the map through a Field: the exact signed distance (negative inside
obstacles, with a gradient toward the nearest free point), or the unsigned one (clipped at 0 inside,
no gradient there), which is what a distance-only map gives an optimizer.

Everything is batched: one map call answers all waypoints (and all robot spheres) of an iteration.
"""
import time
from dataclasses import dataclass, field

import numpy as np

import eodm


def hinge(clearance, eps):
    """CHOMP's obstacle cost c(d) of a clearance d and its slope c'(d): linear (slope -1) inside,
    a quadratic that meets it with slope -1 at d = 0 and flattens to 0 at the margin eps, 0 beyond."""
    d = np.asarray(clearance, dtype=float)
    cost = np.where(d < 0, -d + eps / 2, np.where(d < eps, (d - eps) ** 2 / (2 * eps), 0.0))
    slope = np.where(d < 0, -1.0, np.where(d < eps, (d - eps) / eps, 0.0))
    return cost, slope


class Field:
    """The distance an optimizer is given: signed=True is the map's exact signed distance and its
    gradient (defined inside obstacles too); signed=False emulates an unsigned field, the distance
    clipped at 0 inside obstacles with a zero gradient there."""

    def __init__(self, m, signed, metric="euclidean"):
        self.map, self.signed, self.metric = m, signed, metric
        lo, hi = m.extent
        self.lo, self.hi = np.array(lo, dtype=float), np.array(hi, dtype=float)

    def __call__(self, points):
        """(distance (n,), gradient (n, d)) at the points; outside the map both are zero, and the
        optimizer keeps its points inside the extent (clip) so that this only happens on the border."""
        points = np.ascontiguousarray(points, dtype=float)
        if self.signed:
            d = self.map.signed_distance(points, metric=self.metric)
            g = self.map.gradient(points, metric=self.metric)
        else:
            d = self.map.distance(points, metric=self.metric)
            g = self.map.gradient(points, metric=self.metric)
            g[~(d > 0)] = 0.0  # an unsigned field knows no direction inside an obstacle
        off = np.isnan(d)
        d[off] = 0.0
        g[off] = 0.0
        return d, g

    def clip(self, points, pad):
        """The points moved inside the extent by pad (the map answers NaN beyond it)."""
        return np.clip(points, self.lo + pad, self.hi - pad)


def smoothness_metric(n):
    """A = K^T K for the n free waypoints, K the first finite differences of the whole trajectory
    (fixed ends included): the smoothness cost is 1/2 |K xi + e|^2, its gradient A xi + b."""
    a = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    return a, np.linalg.inv(a)


def smoothness(xi, start, goal):
    """The smoothness cost 1/2 sum |x[i+1] - x[i]|^2 over the whole trajectory and its gradient
    with respect to the free waypoints (n, dof)."""
    full = np.vstack([start, xi, goal])
    v = np.diff(full, axis=0)
    grad = v[:-1] - v[1:]
    return 0.5 * float((v * v).sum()), grad


@dataclass
class Options:
    """The optimizer's parameters; lengths in map units (metres for an OctoMap scan)."""
    eps: float = 0.2            # the hinge's margin: clearance beyond it costs nothing
    obstacle_weight: float = 1.0
    smooth_weight: float = 0.05  # against obstacle_weight, per waypoint
    max_step: float = 0.02      # the largest waypoint move of one step (a trust region)
    max_iterations: int = 400
    kick: float = 0.0           # when stuck, a random smooth displacement this large (0: never)
    patience: int = 40          # stuck: this many steps without the cost falling by 1 %
    seed: int = 0               # of the kicks' random numbers
    extra_iterations: int = 0   # steps taken after the exact check first passes


@dataclass
class Result:
    trajectory: np.ndarray      # (n + 2, dof), the fixed ends included
    success: bool               # the exact check passed
    iterations: int
    seconds: float
    history: list = field(default_factory=list)   # cost per iteration


def optimize(xi0, start, goal, obstacle_gradient, check, options, clip=None):
    """CHOMP's covariant descent from the free waypoints xi0 (n, dof).

    obstacle_gradient(xi) -> (cost, gradient (n, dof)) is the obstacle term; check(trajectory) ->
    bool the exact collision check, run after every step, which ends the descent when it passes
    (then extra_iterations more steps). clip(xi) projects onto the feasible box (the map's extent,
    joint limits). The step is -A^-1 (grad), scaled down so that no waypoint moves farther than
    max_step: CHOMP's 1/eta, chosen per step so that the same options suit any map's scale."""
    n = xi0.shape[0]
    _, a_inv = smoothness_metric(n)
    xi = xi0.copy()
    t0 = time.perf_counter()
    history = []
    passed_at = None
    it = 0
    rng = np.random.default_rng(options.seed)
    shape = np.linalg.cholesky(a_inv)   # noise with covariance A^-1 is smooth along the trajectory
    best, best_at = np.inf, 0
    for it in range(1, options.max_iterations + 1):
        obstacle_cost, g_obs = obstacle_gradient(xi)
        smooth_cost, g_smooth = smoothness(xi, start, goal)
        history.append(options.obstacle_weight * obstacle_cost + options.smooth_weight * smooth_cost)
        step = a_inv @ (options.obstacle_weight * g_obs + options.smooth_weight * g_smooth)
        largest = np.abs(step).max()
        if largest > options.max_step:
            step *= options.max_step / largest
        xi = xi - step
        if clip is not None:
            xi = clip(xi)
        if options.kick > 0 and passed_at is None:
            if history[-1] < 0.99 * best:
                best, best_at = history[-1], it
            elif it - best_at >= options.patience:
                # A local minimum (CHOMP's gradient stalls where a wall is crossed head on: the
                # push is along the path and projected away): a smooth random displacement, after
                # which the descent goes on (in the spirit of CHOMP's Hamiltonian Monte Carlo restarts).
                noise = shape @ rng.standard_normal(xi.shape)
                xi = xi + noise * (options.kick / np.abs(noise).max())
                if clip is not None:
                    xi = clip(xi)
                best, best_at = np.inf, it
        trajectory = np.vstack([start, xi, goal])
        if passed_at is None and check(trajectory):
            passed_at = it
        if passed_at is not None and it >= passed_at + options.extra_iterations:
            break
    trajectory = np.vstack([start, xi, goal])
    success = check(trajectory)
    return Result(trajectory, success, it, time.perf_counter() - t0, history)


def straight_line(start, goal, n):
    """The n free waypoints evenly spaced on the segment from start to goal."""
    s = np.linspace(0.0, 1.0, n + 2)[1:-1, None]
    return start[None, :] + s * (goal - start)[None, :]


def workspace_gradient(fld, centres, ends, radii, eps):
    """CHOMP's obstacle functional over body spheres and its gradient in the workspace.

    centres (m, s, 3): the s sphere centres at the m free waypoints; ends (2, s, 3) those at the
    fixed start and goal; radii (s,). The cost is the hinge of each sphere's clearance weighted by
    its speed, sum c(d - r) |x'|, which makes it the line integral of c along the sphere's path and
    so independent of how the waypoints are spaced along it. Its functional gradient (Ratliff et
    al. 2009) is |x'| (P grad c - c kappa) with P = I - x'x'^T/|x'|^2 the projection off the
    direction of motion and kappa = P x'' / |x'|^2 the path's curvature: a push along the path
    only slides waypoints along it, bunching them on either side of an obstacle with one long
    segment through it, so it is removed."""
    full = np.concatenate([ends[:1], centres, ends[1:]])
    vel = 0.5 * (full[2:] - full[:-2])
    acc = full[2:] - 2 * full[1:-1] + full[:-2]
    m, s, _ = centres.shape
    d, g = fld(centres.reshape(-1, 3))
    cost, slope = hinge(d - np.tile(radii, m), eps)
    cost, slope, g = cost.reshape(m, s, 1), slope.reshape(m, s, 1), g.reshape(m, s, 3)
    speed = np.linalg.norm(vel, axis=2, keepdims=True)
    moving = speed > 1e-12  # a sphere that does not move (the base) has no path to bend
    unit = np.divide(vel, speed, out=np.zeros_like(vel), where=moving)
    push = slope * g
    push = push - unit * (unit * push).sum(axis=2, keepdims=True)
    kappa = acc - unit * (unit * acc).sum(axis=2, keepdims=True)
    kappa = np.divide(kappa, speed ** 2, out=np.zeros_like(kappa), where=moving)
    return float((cost * speed).sum()), speed * (push - cost * kappa)


def configuration_space_map(m, radius, lin_path, eodm_path):
    """The map of a sphere's centre: every voxel of m's grid whose centre lies within `radius`
    (Euclidean) of an obstacle is black, and so is everything beyond m's extent (where m is not
    free either). Written as a .lin in m's world frame and compiled to eodm_path.

    A scan's clutter leaves free channels narrower than the sphere inside furniture; in m the
    signed distance rises toward them, so a waypoint pushed out of an obstacle can settle in one
    where it still collides. Here such a channel is obstacle, and the signed distance leads out of
    the clutter as a whole: the optimizer sees the sphere as a point in this map (the exact check
    of its result is still of the sphere in m)."""
    n = 1 << m.levels
    v = m.voxel_size
    origin = np.array(m.origin, dtype=float)
    lo, hi = np.array(m.extent[0]), np.array(m.extent[1])
    first = np.round((lo - origin) / v).astype(int)
    last = np.round((hi - origin) / v).astype(int)
    black = np.ones((n, n, n), dtype=bool)                 # indexed [x, y, z]
    axes = [np.arange(first[a], last[a]) for a in range(3)]
    gx, gy, gz = np.meshgrid(*axes, indexing="ij")
    centres = origin + (np.stack([gx.ravel(), gy.ravel(), gz.ravel()], 1) + 0.5) * v
    near = m.collides(centres, radius, metric="euclidean").reshape(gx.shape)
    black[first[0]:last[0], first[1]:last[1], first[2]:last[2]] = near
    # Whole black octree cells become one node each: the coarsest cells first, then what they miss.
    levels = [black]
    while levels[-1].shape[0] > 1:
        c = levels[-1].shape[0] // 2
        levels.append(levels[-1].reshape(c, 2, c, 2, c, 2).all(axis=(1, 3, 5)))
    lines = [f"levels {m.levels}", f"{n} {n} {n}",
             f"# eodm-world: origin {origin[0]!r} {origin[1]!r} {origin[2]!r} voxel-size {v!r}"]
    for k in range(len(levels) - 1, -1, -1):               # k: log2 of the cell's edge in voxels
        full = levels[k]
        if k + 1 < len(levels):
            parent = levels[k + 1].repeat(2, 0).repeat(2, 1).repeat(2, 2)
            full = full & ~parent
        idx = np.argwhere(full) << k                       # the cells' base voxels
        depth = m.levels - k
        if len(idx) == 0 or depth == 0:
            continue
        bits = np.arange(m.levels - 1, k - 1, -1)          # one digit per level, root first
        digits = sum(((idx[:, a:a + 1] >> bits[None, :]) & 1) << a for a in range(3))
        text = (digits + ord("0")).astype(np.uint8).view(f"S{depth}").ravel()
        lines.extend(code.decode() + f" {depth}" for code in text)
    with open(lin_path, "w") as f:
        f.write("\n".join(lines) + "\n")
    eodm.build(lin_path, eodm_path)
    return eodm.Map.open(eodm_path)


# ---- (a) a sphere robot: a point of radius R moving in the map's space ----------------------------

def sphere_obstacle_term(fld, start, goal, radius, eps):
    """The obstacle term of one sphere of this radius whose centre is the waypoint."""
    ends = np.stack([start, goal])[:, None, :]
    radii = np.array([radius])

    def term(xi):
        cost, grad = workspace_gradient(fld, xi[:, None, :], ends, radii, eps)
        return cost, grad[:, 0, :]
    return term


def sphere_path_is_free(m, trajectory, radius, metric="euclidean"):
    """Exact: the sphere swept along every segment between consecutive waypoints (first_contact,
    docs/math.md §11) touches no obstacle and stays in the map."""
    motion = m.first_contact(trajectory[:-1], trajectory[1:], radius, metric=metric)
    return bool((motion.status == eodm.FREE).all())


def optimize_sphere(m, start, goal, radius, signed, n=40, options=None, metric="euclidean", cspace=None):
    """A sphere of this radius from start to goal, from the straight line, with the signed or the
    unsigned field; the result's success is the exact swept check in m. cspace, a configuration_space_map of m for this radius, steers the
    descent instead of m (the sphere a point in it); the check is still in m."""
    options = options or Options()
    fld = Field(cspace if cspace is not None else m, signed, metric)
    bounds = Field(m, signed, metric)
    return optimize(straight_line(start, goal, n), start, goal,
                    sphere_obstacle_term(fld, start, goal, 0.0 if cspace is not None else radius,
                                         options.eps),
                    lambda traj: sphere_path_is_free(m, traj, radius, metric),
                    options, clip=lambda xi: bounds.clip(xi, radius))


# ---- (b) a robot of collision spheres (the Panda), in joint space ----------------------------------

class SphereRobot:
    """An eodm.Robot at a fixed base: sphere centres of a batch of configurations, and their
    Jacobians by finite differences (the Python API poses, it does not differentiate)."""

    def __init__(self, robot, base, units_per_metre=1.0, step=1e-5):
        self.robot, self.base, self.units = robot, np.asarray(base, dtype=float), units_per_metre
        self.lower, self.upper = np.array(robot.lower_limits), np.array(robot.upper_limits)
        self.step = step
        self.radii = np.array(robot.pose(np.zeros(robot.dof), base=self.base, units_per_metre=self.units).radii)

    def centres(self, q):
        """(m, spheres, 3) for configurations (m, dof)."""
        return np.stack([self.robot.pose(qi, base=self.base, units_per_metre=self.units).centres for qi in q])

    def centres_and_jacobians(self, q):
        """Centres (m, s, 3) and d centre / d q (m, s, 3, dof), by forward differences."""
        m, dof = q.shape
        shifted = np.repeat(q[:, None, :], dof + 1, axis=1)
        shifted[:, 1:, :] += self.step * np.eye(dof)[None]
        c = self.centres(shifted.reshape(-1, dof)).reshape(m, dof + 1, -1, 3)
        jac = (c[:, 1:] - c[:, :1]) / self.step            # (m, dof, s, 3)
        return c[:, 0], jac.transpose(0, 2, 3, 1)

    def clip(self, q):
        return np.clip(q, self.lower, self.upper)

    def collides(self, m, q):
        """Whether each configuration (m, dof) has a sphere touching an obstacle or leaving the map
        (eodm's exact Euclidean check, one batch)."""
        return self.robot.collides(m, np.ascontiguousarray(q), base=self.base, units_per_metre=self.units)


def robot_obstacle_term(fld, body, q_start, q_goal, eps):
    """CHOMP's obstacle term summed over the robot's spheres, taken to joint space through each
    sphere's Jacobian: J^T (the sphere's workspace gradient)."""
    ends = body.centres(np.stack([q_start, q_goal]))

    def term(xi):
        centres, jac = body.centres_and_jacobians(xi)
        cost, grad = workspace_gradient(fld, centres, ends, body.radii, eps)
        return cost, np.einsum("msk,mskj->mj", grad, jac)
    return term


def robot_path_is_free(m, body, trajectory, resolution=1e-3, metric="euclidean"):
    """Every sphere stays clear along the whole joint-space polyline: states interpolated so that
    no sphere centre moves more than `resolution` between neighbours, each sphere checked with its
    radius grown by resolution / 2. A point of a sphere's path lies within half a step (of path
    length, which the chord approximates to second order at this spacing) of a checked centre, so a
    free answer means the true radius is clear along the path."""
    # A quick necessary test first: the exact spheres at states about a centimetre apart, in one
    # batch; any collision there is a real one, and most descent steps end here.
    if body.collides(m, densify(body, trajectory, 10 * resolution)).any():
        return False
    states = densify(body, trajectory, resolution)
    centres = body.centres(states)
    if np.linalg.norm(np.diff(centres, axis=0), axis=2).max() > resolution:
        return False  # densify() ensures this; the argument above rests on it, so it is checked
    pts = centres.reshape(-1, 3)
    radii = np.tile(body.radii + resolution / 2, len(states))
    return not m.collides(pts, radii, metric=metric).any()


def densify(body, trajectory, resolution):
    """States along the joint-space polyline, so close that no sphere centre moves more than
    resolution between neighbours (measured on the dense states, refined until it holds)."""
    out = [trajectory[:1]]
    for a, b in zip(trajectory[:-1], trajectory[1:]):
        count = 1
        while True:
            s = np.linspace(0.0, 1.0, count + 1)[:, None]
            states = a[None, :] + s * (b - a)[None, :]
            step = np.linalg.norm(np.diff(body.centres(states), axis=0), axis=2).max()
            if step <= resolution:
                break
            count = int(np.ceil(count * step / resolution * 1.05)) + 1
        out.append(states[1:])
    return np.concatenate(out)


def optimize_robot(m, body, q_start, q_goal, signed, n=30, options=None, check=None, metric="euclidean"):
    """The robot from q_start to q_goal in joint space, from the straight line, with the signed or
    the unsigned field. check(trajectory) -> bool decides success (by default robot_path_is_free)."""
    options = options or Options()
    fld = Field(m, signed, metric)
    check = check or (lambda traj: robot_path_is_free(m, body, traj, metric=metric))
    return optimize(straight_line(q_start, q_goal, n), q_start, q_goal,
                    robot_obstacle_term(fld, body, q_start, q_goal, options.eps), check, options, clip=body.clip)
