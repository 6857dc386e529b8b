"""impulse: Python API and PyTorch training for the impulse simulator.

The compiled module ``_impulse`` (build/python) exposes scenes, steppers and step
problems (the eq. 9 potential and its gradient from the C++ energies), and
``_impulse_files`` the file readers and writers, which load without the simulator; this package adds the PyTorch MomentumGNN and MeshGraphNets models that
mirror the C++ steppers, the weights exporter and the trainer. See docs/python.md.
"""
import os as _os
import sys as _sys

_here = _os.path.dirname(_os.path.abspath(__file__))
for _candidate in (_os.environ.get("IMPULSE_BUILD_PYTHON", ""),
                   _os.path.join(_here, "..", "..", "build", "python")):
    if _candidate and _os.path.isdir(_candidate) and _candidate not in _sys.path:
        _sys.path.insert(0, _candidate)

# The file formats load without the simulator (_impulse_files links no mesher);
# the rest of the bindings (_impulse: scenes, steppers, step problems) load on
# first use, so that a tool that only reads files (impulse.report) does not
# load the simulator.
from _impulse_files import (read_dataset, read_trajectory, write_dataset,  # noqa: E402,F401
                            WeightsError, DatasetError, TrajectoryError, OutputError)

_SIMULATOR_NAMES = ("load_scene", "make_stepper", "write_trajectory", "stepper_names", "StepProblem", "SceneError")


def __getattr__(name):
    """The simulator's bindings (PEP 562: loaded when first asked for)."""
    if name in _SIMULATOR_NAMES:
        import _impulse
        return getattr(_impulse, name)
    raise AttributeError(f"module 'impulse' has no attribute {name!r}")


__all__ = ["load_scene", "make_stepper", "read_dataset", "read_trajectory", "write_dataset",
           "write_trajectory", "stepper_names", "StepProblem", "SceneError", "WeightsError", "DatasetError",
           "TrajectoryError", "OutputError"]
