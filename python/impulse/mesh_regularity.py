"""How irregular a solid's rest mesh is, in the two measures docs/training.md uses
("Rest meshes with slivers"): per-tet mean-ratio quality and per-edge volume factor.

    python3 -m impulse.mesh_regularity scenes/paper/armadillo.json data/solid.h5 data/solid_jitter.h5

For a scene, its tets; for a dataset, every trajectory's. Prints the 1st, 10th,
50th, 90th and 99th percentiles of:

- quality `q = 6 sqrt(2) V / l_rms^3` (1 for the regular tet, 0 for a flat one;
  Liu and Joe 1994; the formula of datagen/rest_mesh_jitter.hpp);
- `log10 r_e`, the edge volume factor `r_e = (sum of the rest volumes of the tets
  around edge e) / (the mean lumped volume of its two vertices)`. An edge's
  stiffness-to-mass ratio is about `E / (rho l_e^2)` times `r_e`; the network's
  features carry E, rho and l_e, not `r_e`, so a mesh whose `r_e` spreads more
  than the training meshes' asks for a response the features do not carry.
"""
import argparse
import sys

import h5py
import numpy as np

from .inversion import scene_tets, volume_ratios

TET_EDGES = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
PERCENTILES = [1, 10, 50, 90, 99]


def tet_volumes(x, tets):
    """Unsigned rest volumes (m^3), shape (T,): impulse.inversion's signed ones, unsigned."""
    return np.abs(volume_ratios(x, tets, np.ones(len(tets))))


def mean_ratio_quality(x, tets):
    """q = 6 sqrt(2) V / l_rms^3 per tet, shape (T,)."""
    squared = sum(np.sum((x[tets[:, i]] - x[tets[:, j]]) ** 2, axis=1) for i, j in TET_EDGES)
    l_rms = np.sqrt(squared / 6.0)
    return 6.0 * np.sqrt(2.0) * tet_volumes(x, tets) / l_rms ** 3


def edge_volume_factors(x, tets):
    """r_e per unique mesh edge, shape (E,)."""
    volumes = tet_volumes(x, tets)
    lumped = np.zeros(len(x))
    np.add.at(lumped, tets.ravel(), np.repeat(volumes / 4.0, 4))
    ends = np.concatenate([np.sort(tets[:, [i, j]], axis=1) for i, j in TET_EDGES])
    keys = ends[:, 0].astype(np.int64) * len(x) + ends[:, 1]
    unique, inverse = np.unique(keys, return_inverse=True)
    around = np.bincount(inverse, weights=np.tile(volumes, 6))
    a, b = unique // len(x), unique % len(x)
    return around / (0.5 * (lumped[a] + lumped[b]))


def meshes(path):
    """[(rest positions, tets)] of a scene file's solids or of a dataset's trajectories."""
    if path.endswith(".h5"):
        with h5py.File(path, "r") as f:
            out = [(f[f"trajectories/{k}/rest_positions"][:], f[f"trajectories/{k}/tets"][:]) for k in f["trajectories"]]
    else:
        import _impulse
        scene = _impulse.load_scene(path)
        try:
            out = [(np.asarray(scene.model["rest_positions"]), scene_tets(scene))]  # every solid's tets, global ids
        except SystemExit as e:
            raise SystemExit(f"{path}: {e}") from None
    out = [(x, t) for x, t in out if len(t)]
    if not out:
        raise SystemExit(f"{path}: no tetrahedra (no solid bodies)")
    return out


def summary(path):
    """{'quality': percentiles, 'log10_edge_factor': percentiles, 'tets': count}."""
    parts = meshes(path)
    quality = np.concatenate([mean_ratio_quality(x, t) for x, t in parts])
    factor = np.concatenate([edge_volume_factors(x, t) for x, t in parts])
    return {"quality": np.percentile(quality, PERCENTILES), "log10_edge_factor": np.percentile(np.log10(factor), PERCENTILES),
            "tets": len(quality)}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.mesh_regularity", description=__doc__.split("\n\n")[0])
    p.add_argument("paths", nargs="+", help="scene files (.json) or datasets (.h5)")
    a = p.parse_args(argv)
    head = "/".join(f"p{q}" for q in PERCENTILES)
    for path in a.paths:
        s = summary(path)
        q = " ".join(f"{v:.2f}" for v in s["quality"])
        r = " ".join(f"{v:.2f}" for v in s["log10_edge_factor"])
        spread = s["log10_edge_factor"][3] - s["log10_edge_factor"][1]
        print(f"{path}: {s['tets']} tets; quality {head} {q}; log10 edge factor {head} {r} (p90 - p10 {spread:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
