"""ogskel.skeletonize, read_points, Skeleton: in process."""
import os
import re
import threading

import numpy as np
import pytest

import ogskel
from conftest import SOURCE_DIR, tree_cloud

UTM = np.array([500000.0, 5400000.0, 300.0])


def _struct_fields(text, name, prefix):
    body = text[text.index("struct %s {" % name):]
    body = body[:body.index("\n};")]
    names = []
    for line in body.splitlines()[1:]:
        line = line.split("//")[0]
        if "enum" in line or "(" in line:
            continue
        m = re.match(r"\s*(?:std::)?([A-Za-z_][\w:]*)\s+([a-z_][a-z0-9_]*)\s*(?:=[^=].*)?;", line)
        if not m:
            continue
        if "struct %s {" % m.group(1) in text:
            names += _struct_fields(text, m.group(1), prefix + m.group(2) + "_")
        else:
            names.append(prefix + m.group(2))
    return names


def header_fields():
    """The flat names of SkeletonizeOptions' fields and its stage structs' (path with '_' for '.')."""
    core = os.path.join(SOURCE_DIR, "core/include/ogskel/core")
    text = "".join(open(os.path.join(core, f)).read() for f in sorted(os.listdir(core)))
    return _struct_fields(text, "SkeletonizeOptions", "")


def other_value(info):
    """A valid value other than the default."""
    d = info["default"]
    if info["type"] == "bool":
        return d != "true"
    if info["type"] == "int":
        return int(d) - 1 if int(d) > 0 else 1
    return 0.8 * float(d) if float(d) != 0 else 0.5


def test_every_core_option_is_a_keyword():
    assert list(ogskel.OPTIONS) == header_fields()


@pytest.mark.parametrize("name", list(ogskel.OPTIONS))
def test_each_option_reaches_the_core(name, tree):
    info = ogskel.OPTIONS[name]
    sk = ogskel.skeletonize(tree, **{name: other_value(info)})  # accepted, valid
    assert len(sk.nodes) > 0
    if name == "compute_labels":
        assert sk.labels is not None and len(sk.labels) == len(tree)


def test_skeleton_arrays(tree):
    sk = ogskel.skeletonize(tree, compute_labels=True)
    n = len(sk.nodes)
    assert sk.nodes.shape == (n, 3) and sk.nodes.dtype == np.float64
    assert sk.edges.shape[1] == 2 and sk.edges.dtype == np.uint32
    assert (sk.edges[:, 0] < sk.edges[:, 1]).all() and (sk.edges < n).all()
    assert sk.radius.shape == (n,) and (sk.radius > 0).all()
    assert sk.weight.shape == (n,)
    assert sk.labels.dtype == np.int64 and sk.labels.shape == (len(tree),)
    assert ((sk.labels >= -1) & (sk.labels < n)).all()
    assert sk.weight.sum() == pytest.approx((sk.labels >= 0).sum())
    assert sk.stats["points"] == len(tree)
    assert sk.stats["components"] == 1 and sk.stats["cycles"] == 0
    assert "stray_points" in sk.stats
    assert ogskel.skeletonize(tree).labels is None


def test_to_networkx(tree):
    import networkx as nx
    sk = ogskel.skeletonize(tree)
    g = sk.to_networkx()
    assert g.number_of_nodes() == len(sk.nodes) and g.number_of_edges() == len(sk.edges)
    assert nx.is_tree(g)  # a trunk and two branches
    # Four tips: the trunk's foot and top (it runs on 4 units past the fork)
    # and the two branches' ends.
    assert sum(1 for _, d in g.degree() if d == 1) == 4
    assert g.nodes[0]["position"] == tuple(sk.nodes[0])
    assert g.nodes[0]["radius"] == sk.radius[0]


def test_float32_float64_and_strided_inputs_agree(tree):
    a = ogskel.skeletonize(tree)
    assert ogskel.skeletonize(tree.astype(np.float64)) == a
    wide = np.zeros((len(tree), 5), np.float32)
    wide[:, 1:4] = tree
    assert ogskel.skeletonize(wide[:, 1:4]) == a  # not contiguous: copied, same result
    assert ogskel.skeletonize(tree.tolist()) == a  # any sequence of triples


def test_georeferenced_float64_gives_the_same_skeleton_shifted(tree):
    at0 = ogskel.skeletonize(tree.astype(np.float64))
    utm = ogskel.skeletonize(tree.astype(np.float64) + UTM)
    assert len(utm.nodes) == len(at0.nodes)
    assert np.array_equal(utm.edges, at0.edges)
    assert np.array_equal(utm.nodes, at0.nodes + UTM)
    assert np.array_equal(utm.radius, at0.radius)
    # float32 cannot hold it: that is what the origin is for.
    snapped = ogskel.skeletonize((tree.astype(np.float64) + UTM).astype(np.float32))
    assert not (len(snapped.nodes) == len(at0.nodes)
                and np.allclose(snapped.nodes, at0.nodes + UTM, atol=1e-3))


def test_bad_input_raises_value_error_with_the_core_message(tree):
    bad = tree.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="point 7 has a non-finite y"):
        ogskel.skeletonize(bad)
    with pytest.raises(ValueError, match="empty"):
        ogskel.skeletonize(np.zeros((0, 3), np.float32))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        ogskel.skeletonize(np.zeros((10, 2), np.float32))
    with pytest.raises(ValueError, match=r"reeb.slab_width must be in \[1, 100\], got 0.1"):
        ogskel.skeletonize(tree, reeb_slab_width=0.1)
    with pytest.raises(ValueError, match="reeb_slab_width: expected a number"):
        ogskel.skeletonize(tree, reeb_slab_width="fast")
    with pytest.raises(ValueError, match="raw: expected true or false"):
        ogskel.skeletonize(tree, raw=1)
    with pytest.raises(TypeError, match="unexpected keyword argument 'slab'"):
        ogskel.skeletonize(tree, slab=1)
    with pytest.raises(FileNotFoundError, match="missing.ply"):
        ogskel.read_points("missing.ply")


def test_threads_run_at_once_and_agree(tree):
    expected = ogskel.skeletonize(tree)
    results = [None] * 4

    def run(i):
        results[i] = ogskel.skeletonize(tree)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(r == expected for r in results)


@pytest.mark.parametrize("fmt", ["json", "ply", "obj", "swc"])
def test_save_and_load(tmp_path, tree, fmt):
    sk = ogskel.skeletonize(tree.astype(np.float64) + UTM)
    path = tmp_path / ("tree." + fmt)
    sk.save(path)
    back = ogskel.Skeleton.load(path)
    assert np.array_equal(back.nodes, sk.nodes)  # shortest round-trip text: exact
    assert np.array_equal(back.edges, sk.edges)
    if fmt in ("json", "ply"):
        assert np.array_equal(back.radius, sk.radius)


def test_read_points_is_in_the_files_coordinates(tmp_path, tree):
    path = tmp_path / "utm.xyz"
    np.savetxt(path, tree.astype(np.float64) + UTM, fmt="%.17g")
    pts = ogskel.read_points(path)
    assert pts.dtype == np.float64
    assert np.array_equal(pts, tree.astype(np.float64) + UTM)
    assert ogskel.skeletonize(pts) == ogskel.skeletonize(tree.astype(np.float64) + UTM)
