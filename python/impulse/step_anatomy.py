"""What a network's step does on one dataset state, against implicit Euler's.

    python3 -m impulse.step_anatomy --config python/configs/momentum_gnn_cloth_line_search.json \
        --weights assets/weights/momentum_gnn_cloth.h5 --dataset data/cloth.h5 --trajectory 16 --frames 5 30

Per frame: the improvement implicit Euler makes, Phi(x_m) - Phi(x_IE) (J, its
step re-solved at the config's validation_tolerance); how far implicit Euler
and the network move the vertices from the momentum step (max |x - x_m|, m);
the cosine between the two displacements (all vertices, flattened); the line
search's alpha along the network's step (impulse.line_search, the steppers'
search); and the optimality gap of the network alone and after the search.
A state on which implicit Euler barely moves off the momentum step makes the
gap's denominator tiny (docs/training.md, "How many states the held-out gap
rests on").
"""
import argparse
import sys

import numpy as np
import torch

from . import data, train
from . import line_search as line_search_module
from .weights import load_weights


def anatomy(c, net, traj, frame):
    """dict of the quantities above for the state at `frame` of `traj`."""
    r = train.FrameReference(c, traj, frame, c["validation_tolerance"])
    with torch.no_grad():
        x_net = train.predict(net, traj, r.t, r.x, r.v, r.x_m).cpu().numpy()
    x_searched, alpha = line_search_module.searched(traj.problem, r.x_m, x_net)
    d_ie, d_net = (r.x_ie - r.x_m).ravel(), (x_net - r.x_m).ravel()
    norms = np.linalg.norm(d_ie) * np.linalg.norm(d_net)
    return {"improvement": r.phi_m - r.phi_ie,
            "ie_displacement": float(np.abs(d_ie).max()), "network_displacement": float(np.abs(d_net).max()),
            "cosine": float(d_ie @ d_net / norms) if norms > 0 else float("nan"),
            "alpha": float(alpha), "gap_network": r.gap(x_net), "gap_searched": r.gap(x_searched)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", required=True)
    p.add_argument("--weights", required=True)
    p.add_argument("--dataset", required=True)
    p.add_argument("--trajectory", type=int, required=True, help="index in the dataset")
    p.add_argument("--frames", type=int, nargs="+", required=True)
    a = p.parse_args(argv)
    c = train.load_config(a.config, {})
    net = load_weights(a.weights)
    net.eval()
    trajectories = data.load_trajectories(a.dataset)
    if not 0 <= a.trajectory < len(trajectories):
        raise SystemExit(f"{a.dataset}: no trajectory {a.trajectory} (it has {len(trajectories)})")
    traj = trajectories[a.trajectory]
    for f in a.frames:
        if not 0 <= f < traj.frames() - 1:
            raise SystemExit(f"{a.dataset} trajectory {a.trajectory}: no step from frame {f} "
                             f"(frames 0 to {traj.frames() - 2} have one)")
        r = anatomy(c, net, traj, f)
        print(f"frame {f}: Phi(x_m) - Phi(x_IE) {r['improvement']:.3e} J, max |x_IE - x_m| "
              f"{r['ie_displacement']:.2e} m, max |x_net - x_m| {r['network_displacement']:.2e} m, "
              f"cosine {r['cosine']:.3f}, alpha {r['alpha']:.3g}, gap alone {r['gap_network']:.4g}, "
              f"searched {r['gap_searched']:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
