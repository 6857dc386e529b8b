"""impulse: Python API and PyTorch training for the impulse simulator.

The compiled module ``_impulse`` (build/python) exposes scenes, steppers, step
problems (the eq. 9 potential and its gradient from the C++ energies) and file
readers; this package adds the PyTorch MomentumGNN and MeshGraphNets models that
mirror the C++ steppers, the weights exporter and the trainer. See docs/python.md.
"""
import os as _os
import sys as _sys

_here = _os.path.dirname(_os.path.abspath(__file__))
for _candidate in (_os.environ.get("IMPULSE_BUILD_PYTHON", ""),
                   _os.path.join(_here, "..", "..", "build", "python")):
    if _candidate and _os.path.isdir(_candidate) and _candidate not in _sys.path:
        _sys.path.insert(0, _candidate)

import _impulse  # noqa: E402
from _impulse import (load_scene, make_stepper, read_dataset, read_trajectory,  # noqa: E402,F401
                      write_dataset, write_trajectory, stepper_names, StepProblem, SceneError,
                      WeightsError, DatasetError)

__all__ = ["load_scene", "make_stepper", "read_dataset", "read_trajectory", "write_dataset",
           "write_trajectory", "stepper_names", "StepProblem", "SceneError", "WeightsError", "DatasetError"]
