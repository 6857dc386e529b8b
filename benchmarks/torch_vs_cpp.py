"""C++ MomentumGNN stepper against the PyTorch TorchStepper on the same weights and
scene: median ms per step of each (PyTorch on 2 threads, timed first, before the
C++ network limits OpenBLAS to one thread).

    PYTHONPATH=python:build/python /usr/bin/python3 benchmarks/torch_vs_cpp.py SCENE WEIGHTS STEPS
"""
import json, time, sys, numpy as np, torch, impulse
from impulse.stepping import TorchStepper
from impulse.weights import load_weights
torch.set_num_threads(2)
scene = impulse.load_scene(sys.argv[1]); w = sys.argv[2]; steps = int(sys.argv[3])
problem = impulse.StepProblem.from_scene(scene)
# The network on every step, as TorchStepper runs it: the C++ stepper's default
# skips the pass where its inputs are the rest pass's (a falling sheet), which
# would time no network at all (docs/neural.md, "Skipping the network at rest").
cpp = impulse.make_stepper("momentum-gnn", json.dumps({"weights": w, "skip_at_rest": False}))
ts = TorchStepper(load_weights(w), problem, velocity_projection=True)
def timed(step):
    t, x, v = 0.0, scene.x0, scene.v0
    t, x, v = step(t, x, v)  # warm up / bind
    ms = []
    for k in range(steps):
        s = time.perf_counter(); t, x, v = step(t, x, v); ms.append(1e3 * (time.perf_counter() - s))
    return float(np.median(ms))
with torch.no_grad():
    b = timed(ts.step)  # first: before the C++ network sets OpenBLAS to one thread
    a = timed(lambda t, x, v: cpp.step(scene, t, x, v))
print(f"{sys.argv[1]}: C++ {a:.1f} ms/step, PyTorch {b:.1f} ms/step, PyTorch / C++ {b / a:.2f}")
