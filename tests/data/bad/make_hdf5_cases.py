"""Writes the broken HDF5 files of this corpus (hdf5/*.h5) from freshly made valid ones.

    PYTHONPATH=build/python:python /usr/bin/python3 tests/data/bad/make_hdf5_cases.py build/bin/impulse

The valid files are also the libFuzzer seeds (fuzz/seeds/*/valid.h5).
Each broken file differs from a valid weights file (`impulse weights init`), a
valid one-trajectory dataset (`impulse dataset`) or a valid trajectory
(`impulse run`) in one way, named by the file; cases.json says which error each
must give. The files are committed; run this again only to change the corpus."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(here, "hdf5")
impulse = os.path.abspath(sys.argv[1])
tmp = tempfile.mkdtemp()


def sh(*args):
    subprocess.run([impulse, *args], check=True, stdout=subprocess.DEVNULL)


def variant(source, name, edit):
    path = os.path.join(out, name)
    shutil.copy(source, path)
    with h5py.File(path, "r+") as f:
        edit(f)
    return path


def replace(f, name, data):
    del f[name]
    f[name] = data


weights = os.path.join(tmp, "weights.h5")
sh("weights", "init", "--model", "mgn", "--body", "solid", "--latent", "4", "--layers", "1", "--out", weights)
variant(weights, "weights_wrong_shape.h5", lambda f: replace(f, "layers/000/edge/hidden_weight", np.zeros((4, 5), np.float32)))
variant(weights, "weights_missing_group.h5", lambda f: f.__delitem__("encoder"))
variant(weights, "weights_nan.h5", lambda f: replace(f, "decoder/output_bias", np.full(3, np.nan, np.float32)))
variant(weights, "weights_layer_count.h5", lambda f: f.attrs.__setitem__("layers", 7))
with open(weights, "rb") as f:
    blob = f.read()
with open(os.path.join(out, "weights_truncated.h5"), "wb") as f:
    f.write(blob[: len(blob) // 2])

config = os.path.join(tmp, "tiny.json")
with open(config, "w") as f:
    json.dump({"kind": "solid", "trajectories": 1, "seed": 1, "dt": 0.01, "steps": 2, "record_every": 1,
               "size_x": [0.2, 0.2], "size_y": [0.2, 0.2], "size_z": [0.2, 0.2], "resolution": [0.1, 0.1],
               "gravity": [0, 0, 0]}, f)
dataset = os.path.join(tmp, "dataset.h5")
sh("dataset", config, "--out", dataset, "--quiet")
first = "trajectories/000000"
variant(dataset, "dataset_tet_index_out_of_range.h5",
        lambda f: f[first + "/tets"].__setitem__((0, 0), 10 ** 6))
variant(dataset, "dataset_positions_wrong_shape.h5",
        lambda f: replace(f, first + "/frames/x", np.zeros((3, 5, 2))))
variant(dataset, "dataset_missing_group.h5", lambda f: f.__delitem__("trajectories"))
variant(dataset, "dataset_nan_positions.h5",
        lambda f: f[first + "/frames/x"].__setitem__((1, 0, 0), np.nan))

scene = os.path.join(tmp, "cube.json")
with open(scene, "w") as f:
    json.dump({"time": {"dt": 0.01, "steps": 2}, "bodies": [{"type": "solid", "mesh": {"primitive": "box",
               "size": [0.2, 0.2, 0.2], "resolution": 0.1}}]}, f)
sh("run", scene, "--out", os.path.join(tmp, "run"), "--quiet")
trajectory = os.path.join(tmp, "run", "trajectory.h5")
variant(trajectory, "trajectory_missing_positions.h5", lambda f: f.__delitem__("frames/positions"))
variant(trajectory, "trajectory_tet_index_out_of_range.h5",
        lambda f: f["topology/tets"].__setitem__((0, 1), -3))
variant(trajectory, "trajectory_diagnostics_wrong_shape.h5",
        lambda f: replace(f, "diagnostics/values", np.zeros((3, 5))))
seeds = os.path.join(here, "..", "..", "..", "fuzz", "seeds")
shutil.copy(weights, os.path.join(seeds, "weights_reader", "valid.h5"))
shutil.copy(dataset, os.path.join(seeds, "dataset_reader", "valid.h5"))
shutil.rmtree(tmp)
print("wrote", sorted(os.listdir(out)))
