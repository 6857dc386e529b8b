"""The file formats' bindings load without the simulator: `_impulse_files`
links no mesher, nor does `_impulse` (the build's link rule; the mesher is a
module of its own), `import impulse` and the report
generator load only it, and _impulse re-exports the same functions and error
types, so an error raised by either module is caught under one name."""
import os
import subprocess
import sys

import pytest

import _impulse
import _impulse_files
import impulse


def test_reading_tools_do_not_load_the_simulator():
    code = ("import sys, impulse, impulse.report; impulse.read_trajectory; "
            "print(sorted(m for m in sys.modules if m.startswith('_impulse')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env=dict(os.environ)).stdout.strip()
    assert out == "['_impulse_files']", out


def _linked(path):
    return subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout


def test_neither_module_links_the_mesher():
    """Both extensions load Gmsh and assimp only through the mesher module
    (mesh/meshing.hpp), which the simulator opens on its first mesh."""
    for module in (_impulse_files, _impulse):
        libraries = _linked(module.__file__)
        assert "libgmsh" not in libraries and "libassimp" not in libraries, (module.__name__, libraries)
    mesher = os.path.join(os.path.dirname(_impulse.__file__), "..", "lib", "impulse_mesher.so")
    assert "libgmsh" in _linked(mesher)  # what the test tells apart


def test_both_modules_raise_the_same_error_types(tmp_path):
    assert _impulse.read_dataset is _impulse_files.read_dataset
    assert impulse.WeightsError is _impulse.WeightsError is _impulse_files.WeightsError
    bad = tmp_path / "w.h5"
    bad.write_text("not hdf5")
    with pytest.raises(impulse.WeightsError):
        _impulse_files.validate_weights(str(bad))
    scene = impulse.load_scene(os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "examples",
                                            "spinning_cube.json"))
    with pytest.raises(impulse.OutputError):  # thrown by _impulse's own C++ code
        impulse.write_trajectory(str(tmp_path / "missing" / "t.h5"), scene, [0.0], [scene.x0], [scene.v0])
