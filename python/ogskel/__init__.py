"""ogskel: curve skeletons of point clouds (the Octree-graph method, Cao & Xu 2015).

    import numpy as np, ogskel
    points = ogskel.read_points("tree.ply")          # (N, 3) float64
    sk = ogskel.skeletonize(points, reeb_slab_width=4)  # any SkeletonizeOptions field
    sk.nodes, sk.edges, sk.radius, sk.weight, sk.stats
    graph = sk.to_networkx()
    sk.save("tree.swc")

    with ogskel.Client("localhost:50051") as client:  # an ogskel-server
        remote = client.skeletonize(points, timeout=60, reeb_slab_width=4)

Points are float32 or float64 (N, 3) arrays. float32 C-contiguous arrays are
used without a copy; float64 ones (georeferenced coordinates) are made
relative to an origin in double precision first, so the skeleton comes back
in the input's own coordinates at full precision. Errors are Python
exceptions carrying the core's message: ValueError for bad input or options
(TypeError for an unknown option), FileNotFoundError, TimeoutError for a
remote call past its timeout, ogskel.CancelledError for a cancelled one.
"""
import numpy as np

from ._ogskel import option_table as _option_table
from ._ogskel import read_points as _read_points
from ._ogskel import skeletonize as _skeletonize
from .errors import CancelledError, RemoteError
from .skeleton import Skeleton

__version__ = "0.1.0"

#: Every option skeletonize() and Client.skeletonize() take, as the C++
#: option table describes them: {name: {"path", "type", "doc", "default"}}.
OPTIONS = {o["name"]: o for o in _option_table()}


def skeletonize(points, **options):
    """Returns the Skeleton of an (N, 3) float32 or float64 array.

    `options` are the fields of ogskel::SkeletonizeOptions by their flat name
    (the path with '_' for '.', see ogskel.OPTIONS): raw=True,
    octree_max_points_per_leaf=64, reeb_slab_width=4, compute_labels=True (then Skeleton.labels holds each point's node, -1 for
    none), ... The GIL is released while the core runs.
    """
    if not isinstance(points, np.ndarray):
        points = np.asarray(points, dtype=np.float64)
    return Skeleton._from_dict(_skeletonize(points, options))


def read_points(path):
    """The points of a PLY, XYZ/TXT/CSV, PCD or LAS file, as (N, 3) float64 in the
    file's own coordinates."""
    return _read_points(str(path))


def __getattr__(name):
    # The client needs grpcio and protobuf (python3-grpcio): imported on use.
    if name == "Client":
        from .client import Client
        return Client
    raise AttributeError("module 'ogskel' has no attribute %r" % name)


__all__ = ["skeletonize", "read_points", "Skeleton", "Client", "OPTIONS", "CancelledError",
           "RemoteError"]
