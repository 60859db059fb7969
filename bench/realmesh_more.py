#!/usr/bin/python3
"""realmesh.py under scan conditions that its suite does not have.

usage: realmesh_more.py CMD_TEMPLATE MESH_DIR [realmesh.py's options]
       (--variants defaults to every condition below; --eval-dir DIR, or
       $OGSKEL_EVAL_DIR, says where realmesh.py is: default ../shared/eval
       beside the repository)

The issue's quality bar is held on shapes and scan conditions outside
../shared/eval/realmesh.py as well, so a change that only suits its seven
conditions shows up here. The meshes, references, scoring and pass rules are
realmesh.py's own (this script imports it and replaces only the sampling of
these conditions); each case's seed is derived from its mesh and condition as
realmesh.py does, so runs are repeatable and comparable.

Conditions (noise and distances are fractions of the bounding-box diagonal):
  gradient        density falls tenfold across the shape along a random
                  direction (a scanner's fall-off with distance), about 30k
                  points
  twoviews        two scanner views from roughly opposite random directions;
                  the band that neither sees is missing
  twoviews_noise  the same with noise of sigma 0.3 %
  light_noise     noise of sigma 0.2 % (the suite's is 0.4 %)
  heavy_noise     noise of sigma 0.6 %
  outliers5       5 % stray points, uniform in the box (the suite's: 2 %)
  dense           300k points, clean
"""
import json
import os
import subprocess
import sys

import numpy as np

# The keys realmesh.py's own make_case applies (noise, outliers, points) need
# nothing here; two_views and gradient are sampled by make_case_more.
MORE = {
    "gradient": {"gradient": 10.0},
    "twoviews": {"two_views": True},
    "twoviews_noise": {"two_views": True, "noise": 0.003},
    "light_noise": {"noise": 0.002},
    "heavy_noise": {"noise": 0.006},
    "outliers5": {"outliers": 0.05},
    "dense": {"points": 300000},
}


def eval_dir(argv):
    if "--eval-dir" in argv:
        i = argv.index("--eval-dir")
        path = argv[i + 1]
        del argv[i:i + 2]
        return path
    here = os.path.dirname(os.path.abspath(__file__))
    return os.environ.get("OGSKEL_EVAL_DIR", os.path.join(here, "..", "..", "shared", "eval"))


def flag_values(argv, flag):
    """Every value given to `flag`, as "FLAG VALUE" or "FLAG=VALUE"."""
    out = []
    for i, a in enumerate(argv):
        if a == flag and i + 1 < len(argv):
            out.append(argv[i + 1])
        elif a.startswith(flag + "="):
            out.append(a[len(flag) + 1:])
    return out


def make_case_more(realmesh, original):
    """realmesh.make_case for two views and the gradient; the others go to `original`."""

    def make_case(tool, mesh, work, name, variant, points, seed):
        if not {"two_views", "gradient"} & MORE.get(variant, {}).keys():
            return original(tool, mesh, work, name, variant, points, seed)
        kw = dict(MORE[variant])
        n = kw.pop("points", points)
        base = os.path.join(work, f"{name}.{variant}.{n}")
        if os.path.exists(base + ".ply"):
            return base, json.load(open(base + ".case.json"))
        rng = np.random.default_rng(seed)
        # Sampled denser, so that about n points are left after the views or
        # the gradient drop some (two views keep about 0.6 of the surface, a
        # tenfold gradient 0.39).
        oversample = 2.5 if kw.get("gradient") else 1.6
        subprocess.check_call([tool, "sample", mesh, base + ".raw.ply", str(int(n * oversample)), str(seed)])
        s = realmesh.read_sample(base + ".raw.ply")
        os.remove(base + ".raw.ply")
        pts, nrm = s[:, :3], s[:, 3:]
        diag = float(np.linalg.norm(pts.max(0) - pts.min(0)))
        if kw.get("two_views"):
            v1 = rng.normal(size=3)
            v1 /= np.linalg.norm(v1)
            v2 = -v1 + 0.5 * rng.normal(size=3)
            v2 /= np.linalg.norm(v2)
            pts = pts[(nrm @ v1 < 0.0) | (nrm @ v2 < 0.0)]
        if kw.get("gradient"):
            g = rng.normal(size=3)
            g /= np.linalg.norm(g)
            t = pts @ g
            t = (t - t.min()) / (t.max() - t.min())
            pts = pts[rng.random(len(pts)) < (1.0 / kw["gradient"]) ** t]
        if kw.get("noise"):
            pts = pts + rng.normal(scale=kw["noise"] * diag, size=pts.shape)
        rng.shuffle(pts)
        with open(base + ".ply", "wb") as f:
            f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\n"
                     "property float y\nproperty float z\nend_header\n" % len(pts)).encode())
            f.write(np.ascontiguousarray(pts, dtype="<f4").tobytes())
        case = {"R": np.eye(3).tolist(), "offset": [0.0, 0.0, 0.0], "points": int(len(pts))}
        json.dump(case, open(base + ".case.json", "w"))
        return base, case

    return make_case


def main():
    argv = sys.argv[1:]
    path = eval_dir(argv)
    if not os.path.exists(os.path.join(path, "realmesh.py")):
        sys.exit(f"realmesh_more.py: no realmesh.py in {path} (give --eval-dir DIR or set OGSKEL_EVAL_DIR)")
    sys.path.insert(0, path)
    import realmesh

    realmesh.VARIANTS.update(MORE)
    realmesh.make_case = make_case_more(realmesh, realmesh.make_case)
    given = flag_values(argv, "--variants")
    if not given:
        argv += ["--variants", ",".join(MORE)]
    # A misspelt condition would otherwise end in a KeyError inside realmesh.py.
    unknown = [v for g in given for v in g.split(",") if v not in realmesh.VARIANTS]
    if unknown:
        sys.exit(f"realmesh_more.py: unknown condition(s) {', '.join(unknown)}; "
                 f"known: {', '.join(realmesh.VARIANTS)}")
    if not flag_values(argv, "--work"):
        argv += ["--work", "/tmp/ogskel-realmesh-more"]
    sys.argv = [os.path.join(path, "realmesh.py")] + argv
    realmesh.main()


if __name__ == "__main__":
    main()
