"""EODM: exact distance and collision queries on compiled .eodm maps.

    import eodm, numpy as np
    m = eodm.Map.open("office.eodm")
    d = m.distance(np.array([[1.0, 2.0, 0.5]]))             # exact L1 distance
    d2 = m.distance(points, metric="euclidean")             # exact Euclidean distance
    hit = m.collides(points, 0.1, metric="euclidean")       # spheres of radius 0.1
    eodm.build("scan.bt", "scan.eodm", unknown="occupied")   # the compiler, in-process
    eodm.atlas.build("city.pcd", "city.atlas", tile_size=25.6, resolution=0.1)  # tiles as Dask tasks

Batch calls take an (n, d) or (d,) array, copy it once and release the GIL while they answer. docs/python.md has the whole interface.
"""
from collections import namedtuple

from ._eodm import COLLISION, FREE, NEAR, OUTSIDE, Atlas, Error, Map, Pose, Robot, build, info
from . import atlas  # eodm.atlas.build (the module; eodm.Atlas is the class that reads an atlas)

Closest = namedtuple("Closest", "distance point depth code signed_distance")
Closest.__doc__ = """Map.closest()'s answer: the exact distance, the nearest surface point, the black octree
node at the distance (its depth and Morton code; Map.locational_code names it as the thesis does) and
the signed distance. Outside obstacles the point is a nearest obstacle point; inside one it is a
nearest free point, at minus the signed distance. Where there is no obstacle, depth is -1 and the
point NaN."""

Motion = namedtuple("Motion", "status t")
Motion.__doc__ = """Map.first_contact()'s answer for a sphere swept from start to end: COLLISION with t
the least parameter in [0, 1] at which it touches, OUTSIDE with t where the segment leaves the map
first, FREE with t NaN."""

RobotCheck = namedtuple("RobotCheck", "status distance first_hit collides")
RobotCheck.__doc__ = """A pose checked against a map: per sphere, its status (FREE, COLLISION, OUTSIDE, or NEAR
with rule='conservative') and its centre's distance; the first sphere that is not free (or None); and
whether any is not."""

__all__ = ["Map", "Atlas", "atlas", "Robot", "Pose", "Closest", "Motion", "RobotCheck", "Error", "build", "info",
           "FREE", "COLLISION", "OUTSIDE", "NEAR"]
