"""Skeleton: the result of ogskel.skeletonize and Client.skeletonize."""
import numpy as np

from ._ogskel import read_skeleton as _read_skeleton
from ._ogskel import write_skeleton as _write_skeleton


class Skeleton:
    """A curve skeleton: an undirected graph of nodes and edges.

    nodes   (n, 3) float64, positions in the input's own coordinates
    edges   (m, 2) uint32, node indices a < b, each edge once, sorted
    radius  (n,) float64, local radius of the shape around each node (0: unknown)
    weight  (n,) float64, the number of input points each node absorbed
    labels  (N,) int64, the node each input point went to (-1: none), or None
            unless compute_labels=True
    stats   dict of the run's counts (points, stray_points, components, cycles, ...)
    """

    __slots__ = ("nodes", "edges", "radius", "weight", "labels", "stats")

    def __init__(self, nodes, edges, radius, weight, labels=None, stats=None):
        self.nodes = np.asarray(nodes, dtype=np.float64).reshape(-1, 3)
        self.edges = np.asarray(edges, dtype=np.uint32).reshape(-1, 2)
        self.radius = np.asarray(radius, dtype=np.float64)
        self.weight = np.asarray(weight, dtype=np.float64)
        self.labels = None if labels is None else np.asarray(labels, dtype=np.int64)
        self.stats = dict(stats or {})

    @classmethod
    def _from_dict(cls, d):
        return cls(d["nodes"], d["edges"], d["radius"], d["weight"], d["labels"], d["stats"])

    @classmethod
    def load(cls, path):
        """Reads a skeleton file (JSON, PLY, OBJ or SWC, as ogskel writes them)."""
        return cls._from_dict(_read_skeleton(str(path)))

    def save(self, path, format="auto"):
        """Writes JSON, PLY, OBJ or SWC (by the extension, or format=...), atomically:
        a failed write leaves the old file as it was."""
        _write_skeleton(str(path), self.nodes, self.edges.astype(np.int64), self.radius,
                        self.weight, format)

    def to_networkx(self):
        """A networkx.Graph: node i has attributes position (a 3-tuple), radius and
        weight; one edge per skeleton edge."""
        import networkx as nx
        g = nx.Graph()
        for i, (p, r, w) in enumerate(zip(self.nodes, self.radius, self.weight)):
            g.add_node(i, position=tuple(float(c) for c in p), radius=float(r), weight=float(w))
        g.add_edges_from((int(a), int(b)) for a, b in self.edges)
        return g

    def __eq__(self, other):
        if not isinstance(other, Skeleton):
            return NotImplemented
        same_labels = (self.labels is None and other.labels is None) or (
            self.labels is not None and other.labels is not None
            and np.array_equal(self.labels, other.labels))
        return (np.array_equal(self.nodes, other.nodes) and np.array_equal(self.edges, other.edges)
                and np.array_equal(self.radius, other.radius)
                and np.array_equal(self.weight, other.weight) and same_labels)

    def __repr__(self):
        return "Skeleton(%d nodes, %d edges)" % (len(self.nodes), len(self.edges))
