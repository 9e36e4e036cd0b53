"""The CHOMP example (examples/python/chomp.py, docs/optimization.md) on a map built in-process: a
sphere's straight line through a thick wall. The signed field's gradient inside the wall leads
the trajectory out round its near edge; the unsigned field is zero inside, so the waypoints in
the wall get no push and the line stays where it is. Deterministic: no kicks, no randomness."""
import os
import sys

import numpy as np
import pytest

import eodm
from test_eodm import lin_text

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "python"))
import chomp  # noqa: E402

RADIUS = 1.5  # voxels


@pytest.fixture(scope="module")
def wall_map(tmp_path_factory):
    """32^3 voxels, one wall x in [10, 22), y in [11, 28), every z: 12 voxels thick along the
    line below, whose nearest free side inside the wall is y = 11, 3 voxels off it."""
    nodes = [([x, y, z], 5) for x in range(10, 22) for y in range(11, 28) for z in range(32)]
    tmp = tmp_path_factory.mktemp("chomp")
    (tmp / "wall.lin").write_text(lin_text(3, 5, nodes))
    eodm.build(str(tmp / "wall.lin"), str(tmp / "wall.eodm"))
    return eodm.Map.open(str(tmp / "wall.eodm"), verify="full")


START, GOAL = np.array([3.0, 14.0, 16.0]), np.array([29.0, 14.0, 16.0])


def test_the_straight_line_collides(wall_map):
    line = np.stack([START, GOAL])
    assert not chomp.sphere_path_is_free(wall_map, line, RADIUS)
    assert wall_map.signed_distance(np.array([16.0, 14.0, 16.0]), metric="euclidean") == pytest.approx(-3.0)


def test_signed_field_pushes_out_of_the_wall(wall_map):
    result = chomp.optimize_sphere(wall_map, START, GOAL, RADIUS, signed=True,
                                   options=chomp.Options(eps=2.0, max_step=0.5, max_iterations=400))
    assert result.success
    # exact: every segment swept by the sphere is free, and it went round the near edge (y < 11)
    motion = wall_map.first_contact(result.trajectory[:-1], result.trajectory[1:], RADIUS, metric="euclidean")
    assert (motion.status == eodm.FREE).all()
    assert result.trajectory[:, 1].min() < 11 - RADIUS
    np.testing.assert_array_equal(result.trajectory[0], START)
    np.testing.assert_array_equal(result.trajectory[-1], GOAL)


def test_unsigned_field_gives_no_push_inside(wall_map):
    line = chomp.straight_line(START, GOAL, 40)
    inside = wall_map.distance(line, metric="euclidean") == 0
    assert inside.sum() >= 10
    term = chomp.sphere_obstacle_term(chomp.Field(wall_map, signed=False), START, GOAL, RADIUS, 2.0)
    _, grad = term(line)
    assert not grad[inside].any()
    _, signed_grad = chomp.sphere_obstacle_term(chomp.Field(wall_map, signed=True), START, GOAL, RADIUS, 2.0)(line)
    assert (signed_grad[inside][:, 1] > 0).any()  # the cost falls toward y = 11: its gradient points up y

    result = chomp.optimize_sphere(wall_map, START, GOAL, RADIUS, signed=False,
                                   options=chomp.Options(eps=2.0, max_step=0.5, max_iterations=100))
    assert not result.success and result.iterations == 100
    # stuck: only along-the-line pushes reach it, and CHOMP projects those away
    np.testing.assert_allclose(result.trajectory[:, 1:], np.tile(START[1:], (42, 1)), atol=1e-9)
