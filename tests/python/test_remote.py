"""ogskel.Client against a real ogskel-server: the same results as in process."""
import threading

import numpy as np
import pytest

import ogskel
from test_local import other_value

UTM = np.array([500000.0, 5400000.0, 300.0])


def test_remote_equals_local(server, tree):
    with ogskel.Client(server) as client:
        assert client.skeletonize(tree) == ogskel.skeletonize(tree)
        tuned = dict(reeb_slab_width=4, neighbors_edge_radius=1.4, spurs_min_reach=0.5,
                     embedding_boundary_nodes=False, kisses_enabled=False, compute_labels=True)
        local = ogskel.skeletonize(tree, **tuned)
        remote = client.skeletonize(tree, timeout=60, **tuned)
        assert remote == local
        assert remote.labels is not None
        assert remote.stats["points"] == local.stats["points"]
        assert remote.stats["components"] == local.stats["components"]
        assert not remote == ogskel.skeletonize(tree)  # the options mattered


def test_every_option_is_a_job_options_field(server, tree):
    from ogskel.v1 import skeletonizer_pb2 as pb
    fields = pb.JobOptions.DESCRIPTOR.fields_by_name
    for name, info in ogskel.OPTIONS.items():
        assert info["proto_name"] in fields, name
    with ogskel.Client(server) as client:
        for name, info in ogskel.OPTIONS.items():
            value = other_value(info)
            assert client.skeletonize(tree, **{name: value}) == ogskel.skeletonize(
                tree, **{name: value}), name


def test_georeferenced_through_the_server(server, tree):
    utm = tree.astype(np.float64) + UTM
    with ogskel.Client(server) as client:
        remote = client.skeletonize(utm)
    assert remote == ogskel.skeletonize(utm)
    assert np.array_equal(remote.nodes, ogskel.skeletonize(tree.astype(np.float64)).nodes + UTM)


def test_bad_input_raises_value_error(server, tree):
    with ogskel.Client(server) as client:
        with pytest.raises(ValueError, match=r"reeb.slab_width must be in \[1, 100\]"):
            client.skeletonize(tree, reeb_slab_width=0.1)  # refused before sending
        bad = tree.copy()
        bad[3, 0] = np.inf
        with pytest.raises(ValueError, match="point 3 has a non-finite x"):
            client.skeletonize(bad)  # the server's message
        with pytest.raises(ValueError, match="max-points"):
            client.skeletonize(np.zeros((1000001, 3), np.float32))


def test_timeout_and_cancel_raise(server, tree):
    with ogskel.Client(server) as client:
        with pytest.raises(TimeoutError):
            client.skeletonize(tree, timeout=1e-6)
        cancel = threading.Event()
        cancel.set()
        with pytest.raises(ogskel.CancelledError):
            client.skeletonize(tree, cancel=cancel)
        assert client.skeletonize(tree, cancel=threading.Event()) == ogskel.skeletonize(tree)


def test_server_info(server):
    with ogskel.Client(server) as client:
        info = client.server_info()
    assert info["max_points"] == 1000000 and info["workers"] == 2
