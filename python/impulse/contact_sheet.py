"""Contact sheets of trajectories: a row of 3D snapshots per trajectory file.

    python3 -m impulse.contact_sheet out/torus_ie/trajectory.h5 out/torus_gnn/trajectory.h5 \
        --frames 6 --out docs/scenes/cloth_torus.png

Each row is one trajectory (labelled with its stepper), each column one time,
evenly spaced over the run; the axes span the whole run (or, with --follow, each
snapshot is centred on the body). Shells are drawn as their triangles, solids as the
boundary faces of their tets; the scene's colliders (read from the file's
`scene_json`) as wireframes: planes as a grid, spheres, boxes and tori at their
position at that time (keyframed motion interpolated linearly, which is close
enough for a picture). Only h5py, numpy and matplotlib.
"""
import argparse
import json

import h5py
import numpy as np


def read(path):
    """Positions (N, V, 3), times (N), triangles to draw (F, 3), stepper, scene dict."""
    with h5py.File(path, "r", swmr=True) as f:
        n = f["frames/time"].shape[0]  # complete frames only
        x = f["frames/positions"][:n]
        t = f["frames/time"][:n]
        tris = [f["topology/triangles"][()].reshape(-1, 3)]
        tets = f["topology/tets"][()].reshape(-1, 4)
        if len(tets):
            tris.append(boundary_faces(tets))
        return x, t, np.concatenate(tris), text(f.attrs["stepper"]), json.loads(text(f.attrs["scene_json"]))


def text(attribute):
    return attribute.decode() if isinstance(attribute, bytes) else str(attribute)


def boundary_faces(tets):
    """Faces that belong to exactly one tet (the surface of the solids), (F, 3)."""
    faces = np.concatenate([tets[:, [1, 2, 3]], tets[:, [0, 3, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 1]]])
    key = np.sort(faces, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return faces[counts[inverse.reshape(-1)] == 1]


def translation(collider, t):
    """The collider's centre at time t (keyframes interpolated linearly)."""
    motion = collider.get("motion")
    if motion and motion.get("type") == "keyframes":
        keys = motion["keys"]
        times = [k["time"] for k in keys]
        return np.array([np.interp(t, times, [k["position"][i] for k in keys]) for i in range(3)])
    c = np.array(collider.get("transform", {}).get("translation", [0.0, 0.0, 0.0]), float)
    if motion and motion.get("type") == "velocity":  # rotation left out of the sketch
        c = c + t * np.array(motion.get("linear", [0, 0, 0]), float)
    return c


def collider_lines(collider, t, extent):
    """Polylines (each (K, 3)) that sketch the collider at time t."""
    kind, c = collider["type"], translation(collider, t)
    u = np.linspace(0, 2 * np.pi, 40)
    if kind == "sphere":
        r = collider["radius"]
        return [c + r * np.stack(circle, 1) for circle in
                [(np.cos(u), np.sin(u), 0 * u), (np.cos(u), 0 * u, np.sin(u)), (0 * u, np.cos(u), np.sin(u))]]
    if kind == "torus":
        R, r = collider["major_radius"], collider["minor_radius"]
        lines = [c + np.stack([(R + s * r) * np.cos(u), h * r + 0 * u, (R + s * r) * np.sin(u)], 1)
                 for s, h in [(1, 0), (-1, 0), (0, 1), (0, -1)]]
        for a in np.linspace(0, 2 * np.pi, 12, endpoint=False):
            lines.append(c + np.stack([(R + r * np.cos(u)) * np.cos(a), r * np.sin(u), (R + r * np.cos(u)) * np.sin(a)], 1))
        return lines
    if kind == "box":
        h = np.array(collider["size"], float) / 2
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h + c
        edges = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
        return [corners[[a, b]] for a, b in edges]
    if kind == "plane":
        p = np.array(collider.get("point", [0, 0, 0]), float)
        g = np.linspace(-extent, extent, 5)
        return [p + np.stack([g, 0 * g, s + 0 * g], 1) for s in g] + [p + np.stack([s + 0 * g, 0 * g, g], 1) for s in g]
    return []


def draw(ax, x, tris, scene, t, box):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    # matplotlib's z is up; impulse's y is up: plot (x, z, y).
    xyz = x[:, [0, 2, 1]]
    ax.add_collection3d(Poly3DCollection(xyz[tris], facecolor="#5b8fd6", edgecolor="#2a4d80", linewidth=0.1, alpha=0.9))
    lo, hi = box
    for col in scene.get("colliders", []):
        for line in collider_lines(col, t, 0.5 * (hi - lo).max()):
            ax.plot(line[:, 0], line[:, 2], line[:, 1], color="#888888", linewidth=0.5)
    centre, half = (lo + hi) / 2, 0.5 * (hi - lo).max()
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[2] - half, centre[2] + half)
    ax.set_zlim(centre[1] - half, centre[1] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_axis_off()
    ax.view_init(elev=20, azim=-60)


def frame_box(x, everything, follow):
    """The axis box of one snapshot: the whole run's, or (follow) one around this frame's body."""
    if not follow:
        return everything.min(0), everything.max(0)
    half = 0.6 * (x.max(0) - x.min(0)).max()
    centre = x.mean(0)
    return centre - half, centre + half


def contact_sheet(paths, frames, out, title=None, follow=False):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    runs = [read(p) for p in paths]
    everything = np.concatenate([r[0].reshape(-1, 3) for r in runs])
    fig = plt.figure(figsize=(2.2 * frames, 2.3 * len(runs)))
    for row, (x, t, tris, stepper, scene) in enumerate(runs):
        for col, k in enumerate(np.linspace(0, len(t) - 1, frames).round().astype(int)):
            ax = fig.add_subplot(len(runs), frames, row * frames + col + 1, projection="3d")
            draw(ax, x[k], tris, scene, t[k], frame_box(x[k], everything, follow))
            label = f"t = {t[k]:.2f} s" + (f", y = {x[k][:, 1].mean():.2f} m" if follow else "")
            ax.set_title(f"{stepper}, {label}" if col == 0 else label, fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.contact_sheet", description=__doc__.split("\n\n")[0])
    p.add_argument("trajectories", nargs="+", help="trajectory.h5 files, one row each")
    p.add_argument("--frames", type=int, default=6)
    p.add_argument("--title")
    p.add_argument("--follow", action="store_true", help="centre each snapshot on the body (for long falls)")
    p.add_argument("--out", required=True, help="PNG file")
    a = p.parse_args(argv)
    contact_sheet(a.trajectories, a.frames, a.out, a.title, a.follow)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
