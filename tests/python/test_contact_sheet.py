"""impulse.contact_sheet draws a trajectory (shells, solids' surfaces, colliders)
into a PNG with one row per trajectory."""
import os
import subprocess

import h5py
import numpy as np

from impulse import contact_sheet

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
IMPULSE = os.path.join(ROOT, "build", "bin", "impulse")


def run(scene, out, steps=3):
    subprocess.run([IMPULSE, "run", os.path.join(ROOT, "scenes", "examples", scene), "--stepper", "ie",
                    "--steps", str(steps), "--out", str(out), "--quiet"], check=True)
    return str(out / "trajectory.h5")


def test_boundary_faces_of_one_tet_are_its_four_faces():
    faces = contact_sheet.boundary_faces(np.array([[0, 1, 2, 3], [1, 2, 3, 4]]))
    assert len(faces) == 6  # two tets sharing face (1, 2, 3): 8 faces, the shared one twice
    assert not any(sorted(f) == [1, 2, 3] for f in faces.tolist())


def test_a_cloth_and_a_solid_trajectory_make_a_png(tmp_path):
    cloth = run("cloth_on_sphere.json", tmp_path / "cloth")
    solid = run("bouncing_cube.json", tmp_path / "solid")
    x, t, tris, stepper, scene = contact_sheet.read(solid)
    assert stepper == "ie" and len(t) == 4 and tris.max() < x.shape[1]
    with h5py.File(solid, "r") as f:
        assert len(tris) < 4 * f["topology/tets"].shape[0]  # only the surface
    for follow in (False, True):
        png = tmp_path / f"sheet{follow}.png"
        contact_sheet.main([cloth, solid, "--frames", "3", "--out", str(png)] + (["--follow"] if follow else []))
        assert open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
        assert png.stat().st_size > 5000
