"""The contact splitting's Python pieces: impulse.split_dataset poses the
network's contact-free problem with the same momentum steps, and
impulse.exact_split steps a scene with the exact eq. 9 minimizer as the network
(internal forces only: it conserves the momentum of x_m)."""
import json

import numpy as np
import pytest

import _impulse
from impulse import exact_split, split_dataset



@pytest.fixture(scope="module")
def dropped(make_dataset):
    """Two small cubes dropped onto the ground, far enough to hit it hard."""
    return make_dataset("dropped", {
        "kind": "solid", "trajectories": 2, "seed": 3, "dt": 0.01, "steps": 20, "record_every": 1,
        "size_x": [0.1, 0.15], "size_y": [0.1, 0.15], "size_z": [0.1, 0.15], "resolution": [0.05, 0.06],
        "ie_tolerance": 1e-8, "max_speed": 0.0, "max_spin": 0.0, "affine_amplitude": 0.0,
        "gravity": [0, -9.81, 0], "ground": {"drop_height": [0.05, 0.08], "friction": 0.2}})


def test_the_split_dataset_has_no_ground_and_the_same_momentum_steps(dropped, tmp_path):
    out = str(tmp_path / "split.h5")
    assert split_dataset.main([dropped, "--out", out]) == 0
    original, split = _impulse.read_dataset(dropped), _impulse.read_dataset(out)
    p_original = _impulse.StepProblem.all_from_dataset(dropped)
    p_split = _impulse.StepProblem.all_from_dataset(out)
    contact_frames = 0
    for r, s, po, ps in zip(original["trajectories"], split["trajectories"], p_original, p_split):
        assert po.has_contact and not ps.has_contact and s["ground"] is None
        for k in range(len(r["times"])):
            t, x, v = r["times"][k], np.asarray(r["x"][k]), np.asarray(r["v"][k])
            assert np.array_equal(np.asarray(s["x"][k]), x)
            x_m = po.momentum_step(t, x, v)
            free = x + 0.01 * v + 1e-4 * np.array([0, -9.81, 0])
            contact_frames += np.abs(x_m - free).max() > 1e-6
            assert np.abs(ps.momentum_step(t, x, np.asarray(s["v"][k])) - x_m).max() < 1e-12
    assert contact_frames > 0, "the cubes must reach the ground (else the test shows nothing)"
    # A dataset without a ground is refused.
    with pytest.raises(SystemExit, match="no trajectory has a ground"):
        split_dataset.split_dataset(out, str(tmp_path / "again.h5"))


def ball_on_table(tmp_path, drop=0.03):
    scene = {"time": {"dt": 0.01, "duration": 0.3}, "gravity": [0, -9.81, 0],
             "contact": {"stiffness": 1e6, "thickness": 0.005},
             "bodies": [{"name": "ball", "type": "solid",
                         "mesh": {"primitive": "sphere", "radius": 0.1, "vertex_count": 120},
                         "transform": {"translation": [0, 0.1 + drop, 0]},
                         "material": {"youngs_modulus": 5e4, "poisson_ratio": 0.35, "density": 1000}}],
             "colliders": [{"type": "plane"}]}
    p = tmp_path / "ball.json"
    p.write_text(json.dumps(scene))
    return str(p)


@pytest.mark.parametrize("passes", [1, 3])
def test_the_exact_network_conserves_momentum_and_the_contact_stops_the_ball(tmp_path, passes):
    stepper = exact_split.ExactSplitStepper(ball_on_table(tmp_path), contact_iterations=passes)
    m = np.asarray(stepper.scene.model["masses"])[:, None]
    t, x, v = 0.0, np.asarray(stepper.scene.x0), np.asarray(stepper.scene.v0)
    lowest_speed = 0.0
    for _ in range(30):
        x_m = stepper.problem.momentum_step(t, x, v)
        x_net = stepper.network(t, x, x_m)
        correction = np.abs(x_net - x_m).max()
        # Internal forces only: the minimizer keeps x_m's linear momentum.
        assert np.abs((m * (x_net - x_m)).sum(0)).max() <= 1e-9 * max(correction, 1e-12) * m.sum() + 1e-15
        t, x, v = stepper.step(t, x, v)
        lowest_speed = min(lowest_speed, float((m[:, 0] * v[:, 1]).sum() / m.sum()))
    assert correction > 1e-6, "the ball must be deformed by the impact"
    assert x[:, 1].min() > -1e-3, "the ground holds the ball"
    assert lowest_speed < -0.5, "the ball must fall onto the ground"
    com_v = (m[:, 0] * v[:, 1]).sum() / m.sum()
    assert abs(com_v) < 0.5 * abs(lowest_speed), "and the contact stops it"


def min_volume_ratio(scene, x):
    from impulse.inversion import scene_tets, volume_ratios
    tets = scene_tets(scene)
    rest_volumes = volume_ratios(np.asarray(scene.model["rest_positions"]), tets, np.ones(len(tets)))
    return volume_ratios(x, tets, rest_volumes).min()


def ball_at_rest(tmp_path):
    """The ball of ball_on_table settled on it by implicit Euler: (scene path, scene, t, x, v)."""
    path = ball_on_table(tmp_path, drop=0.001)
    scene, ie = _impulse.load_scene(path), _impulse.make_stepper("ie", "{}")
    t, x, v = 0.0, np.asarray(scene.x0), np.asarray(scene.v0)
    for _ in range(60):
        t, x, v = ie.step(scene, t, x, v)
    return path, scene, t, x, v


def test_one_contact_pass_lets_a_resting_ball_sink_into_its_bottom_layer_and_converged_passes_hold_it(tmp_path):
    """One pass supports a contact vertex by at most about h / (g dt^2) vertex
    weights (exact_split's docstring, docs/neural.md): the ball, resting on a
    few of its 121 vertices, crushes its bottom layer; the passes converge to
    the contact-constrained step and hold it about as implicit Euler does, with
    targets x_m + displacement that are inverted (what a network would read)
    unless the displacements are spread over rings (contact_spread_rings)."""
    path, scene, t0, x0, v0 = ball_at_rest(tmp_path)
    j_ie = min_volume_ratio(scene, x0)
    assert j_ie > 0.8, "implicit Euler holds the ball with its bottom layer barely compressed"
    j_end, j_target = {}, {}
    for passes, rings in ((1, 0), (8, 0), (8, 2)):
        stepper = exact_split.ExactSplitStepper(path, contact_iterations=passes, contact_spread_rings=rings)
        t, x, v = t0, x0, v0
        for _ in range(8):
            t, x, v = stepper.step(t, x, v)
        j_end[passes, rings] = min_volume_ratio(scene, x)
        j_target[passes, rings] = min_volume_ratio(scene, stepper.last_target)
        assert 1 <= stepper.last_passes <= passes
    assert j_end[1, 0] < 0.5 * j_ie, "one pass crushes the bottom layer"
    assert j_end[8, 0] > 0.8 * j_ie, "converged passes hold the ball"
    assert j_target[8, 0] < 0 < j_target[1, 0], "the converged passes' targets are inverted"
    # Spread over 2 rings, the passes hold it too, and their targets stay upright.
    assert j_end[8, 2] > 0.8 * j_ie and j_target[8, 2] > 0.5


def test_exact_split_starts_from_a_frame_of_a_trajectory(tmp_path, capsys):
    path, scene, t, x, v = ball_at_rest(tmp_path)
    trajectory = str(tmp_path / "rest.h5")
    _impulse.write_trajectory(trajectory, scene, [0.0, t], [np.asarray(scene.x0), x], [np.asarray(scene.v0), v])
    assert exact_split.main([path, "--from-trajectory", trajectory, "--frame", "1", "--steps", "1"]) == 0
    row = capsys.readouterr().out.splitlines()[1].split()
    # From the rest state the centre of mass barely moves (from frame 0 it would fall).
    com_y = (np.asarray(scene.model["masses"]) * x[:, 1]).sum() / np.asarray(scene.model["masses"]).sum()
    assert abs(float(row[2]) - com_y) < 2e-3 and int(row[5]) == 1
    assert exact_split.main([path, "--from-trajectory", trajectory, "--frame", "2"]) == 2
    assert "rest.h5: --frame 2 is outside its 2 frames" in capsys.readouterr().err


def test_the_gap_against_the_coupled_step_is_zero_for_it_one_for_the_momentum_step_and_positive_for_the_split(
        tmp_path, capsys):
    """exact_split.step_gap measures as impulse compare does; on a ball resting on
    the table, the splitting with the exact network leaves a gap of its own."""
    path, scene, t, x, v = ball_at_rest(tmp_path)
    stepper = exact_split.ExactSplitStepper(path, contact_iterations=8, contact_spread_rings=2)
    p = stepper.problem
    x_ie = p.solve(t, x, v, 1e-10)[1]
    assert abs(exact_split.step_gap(p, t, x, v, x_ie)) < 1e-6
    assert exact_split.step_gap(p, t, x, v, p.momentum_step(t, x, v)) == pytest.approx(1.0)
    split_gap = exact_split.step_gap(p, t, x, v, stepper.step(t, x, v)[1])
    assert split_gap > 0.1  # 1.40 here: at rest, the split step is no better than the momentum step
    trajectory = str(tmp_path / "rest.h5")
    _impulse.write_trajectory(trajectory, scene, [0.0, t], [np.asarray(scene.x0), x], [np.asarray(scene.v0), v])
    assert exact_split.main([path, "--from-trajectory", trajectory, "--frame", "1", "--steps", "2",
                             "--contact-iterations", "8", "--contact-spread-rings", "2", "--gaps"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("gap") and out[-1].startswith("gap median ") and "over 2 of 2 steps" in out[-1]


def contact_frame(trajectories):
    """A (trajectory, frame) whose momentum step the ground changes."""
    for traj in trajectories:
        for k in range(traj.frames()):
            t, x, v = traj.times[k], traj.x[k], traj.v[k]
            free = x + 0.01 * v + 1e-4 * np.array([0, -9.81, 0])
            if np.abs(traj.problem.momentum_step(t, x, v) - free).max() > 1e-6:
                return traj, k
    raise AssertionError("no frame touches the ground")


def test_the_loss_without_contact_is_eq9_about_the_contact_resolved_momentum_step(dropped, tmp_path):
    from impulse import data, train
    trajectories = data.load_trajectories(dropped)
    train.attach_contact_free_problems(trajectories, dropped)
    traj, k = contact_frame(trajectories)
    t, x, v = traj.times[k], traj.x[k], traj.v[k]
    x_m = traj.problem.momentum_step(t, x, v)
    problem, v_loss = train.loss_problem({"loss_without_contact": True}, traj, x, x_m)
    assert problem is traj.free_problem and not problem.has_contact
    assert np.abs(problem.momentum_step(t, x, v_loss) - x_m).max() < 1e-12
    # Below x_m by 1 cm: without contact the net force is the inertia term's
    # alone (the internal forces sum to zero); the contact problem adds the
    # ground's push on the vertices moved into it.
    y = x_m - np.array([0, 0.01, 0])
    _, g_free = problem.potential_and_gradient(t, x, v_loss, y)
    _, g_contact = traj.problem.potential_and_gradient(t, x, v, y)
    inertia = -np.asarray(traj.model["masses"]).sum() / 0.01 ** 2 * 0.01
    assert abs(g_free.sum(0)[1] - inertia) <= 1e-9 * abs(inertia)
    assert abs(g_contact.sum(0)[1] - inertia) > 0.01 * abs(inertia)
    assert train.loss_problem({"loss_without_contact": False}, traj, x, x_m) == (traj.problem, None)
    # A short run with it, own rollouts included, trains and validates.
    cfg = {"model": "momentum-gnn", "body": "solid", "latent": 8, "layers": 2, "datasets": [dropped],
           "batch_size": 2, "learning_rate": 1e-3, "iterations": 3, "validate_every": 3, "checkpoint_every": 3,
           "validation_samples": 4, "output": str(tmp_path / "run"), "seed": 3, "volume_ratio": True,
           "loss_without_contact": True, "rollout_steps": 2}
    (tmp_path / "run.json").write_text(json.dumps(cfg))
    _, rows, gap = train.train(train.load_config(str(tmp_path / "run.json"), {}), log=lambda *a: None)
    assert len(rows) == 3 and all(np.isfinite(r["loss"]) for r in rows) and gap[2] > 0


def test_the_rollout_dataset_holds_the_network_s_own_states(dropped, tmp_path):
    from impulse import rollout_dataset
    from impulse.stepping import TorchStepper
    from impulse.weights import load_weights
    weights = str(tmp_path / "w.h5")
    _impulse.write_random_weights(weights, "momentum-gnn", "solid", 8, 2, seed=2, scale=0.3)
    out = str(tmp_path / "own.h5")
    # Without the line search, which would cut these random weights' steps back to
    # the momentum step, the reference's own first step here.
    assert rollout_dataset.main([dropped, "--weights", weights, "--out", out, "--no-line-search"]) == 0
    original, own = _impulse.read_dataset(dropped)["trajectories"], _impulse.read_dataset(out)["trajectories"]
    problem = _impulse.StepProblem.all_from_dataset(dropped)[0]
    r, s = original[0], own[0]
    assert len(s["times"]) == len(r["times"]) and s["ground"] == r["ground"]
    assert np.array_equal(np.asarray(s["x"][0]), np.asarray(r["x"][0]))
    t, x, v = TorchStepper(load_weights(weights), problem, line_search=False).step(r["times"][0], np.asarray(r["x"][0]),
                                                                 np.asarray(r["v"][0]))
    assert np.abs(np.asarray(s["x"][1]) - x).max() < 1e-12, "frame 1 is the network's step"
    assert np.abs(np.asarray(s["x"][1]) - np.asarray(r["x"][1])).max() > 1e-6, "not the reference's"
    assert rollout_dataset.main([dropped, "--weights", str(tmp_path / "missing.h5"), "--out", out]) == 2
