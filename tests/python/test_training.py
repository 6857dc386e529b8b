"""The trainer's pieces: the potential's gradient from the bindings, a few
iterations lowering the loss, and data-parallel training equal to one process
with the doubled batch."""
import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

import _impulse
from impulse import data, train
from impulse.weights import load_weights

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
IMPULSE = os.path.join(ROOT, "build", "bin", "impulse")


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    d = tmp_path_factory.mktemp("data")
    cfg = {"kind": "solid", "trajectories": 3, "seed": 5, "dt": 0.02, "steps": 5, "record_every": 1,
           "size_x": [0.1, 0.2], "size_y": [0.1, 0.2], "size_z": [0.1, 0.2],
           "resolution": [0.06, 0.08], "ie_tolerance": 1e-8, "max_speed": 0.5, "max_spin": 2.0}
    (d / "tiny.json").write_text(json.dumps(cfg))
    subprocess.run([IMPULSE, "dataset", str(d / "tiny.json"), "--out", str(d / "tiny.h5"), "--quiet"], check=True)
    return str(d / "tiny.h5")


def test_potential_gradient_matches_finite_differences(dataset):
    p = _impulse.StepProblem.from_dataset(dataset, 0)
    d = _impulse.read_dataset(dataset)["trajectories"][0]
    t, x, v = d["times"][1], np.asarray(d["x"][1]), np.asarray(d["v"][1])
    y = p.momentum_step(t, x, v) + 1e-3 * np.random.default_rng(0).normal(size=x.shape)
    value, grad = p.potential_and_gradient(t, x, v, y)
    assert np.abs(grad).max() > 0
    h = 1e-6
    rng = np.random.default_rng(1)
    for _ in range(10):
        i, c = int(rng.integers(x.shape[0])), int(rng.integers(3))
        yp, ym = y.copy(), y.copy()
        yp[i, c] += h
        ym[i, c] -= h
        fp, fm = p.potential(t, x, v, yp), p.potential(t, x, v, ym)
        assert fp != fm
        assert abs((fp - fm) / (2 * h) - grad[i, c]) <= 1e-5 * np.abs(grad).max()
    # The IE solution is the potential's minimizer: below the momentum step.
    _, x_ie, _ = p.solve(t, x, v, 1e-10)
    assert p.potential(t, x, v, x_ie) < p.potential(t, x, v, p.momentum_step(t, x, v))


def test_all_from_dataset_gives_each_trajectorys_problem_in_file_order(dataset):
    records = _impulse.read_dataset(dataset)["trajectories"]
    problems = _impulse.StepProblem.all_from_dataset(dataset)
    assert len(problems) == len(records) == 3
    for r, p in zip(records, problems):
        one = _impulse.StepProblem.from_dataset(dataset, r["index"])
        rest = np.asarray(p.model["rest_positions"])
        assert rest.shape[0] == np.asarray(r["x"][0]).shape[0]
        assert np.array_equal(rest, np.asarray(one.model["rest_positions"]))
    # The trajectories differ, so the order is checked, not just the count.
    assert np.asarray(problems[0].model["rest_positions"]).shape != np.asarray(problems[1].model["rest_positions"]).shape \
        or not np.array_equal(problems[0].model["rest_positions"], problems[1].model["rest_positions"])


def config(dataset, out, **kw):
    c = {"model": "momentum-gnn", "body": "solid", "latent": 8, "layers": 2, "datasets": [dataset],
         "batch_size": 2, "learning_rate": 3e-3, "iterations": 8, "validate_every": 1000,
         "checkpoint_every": 1000, "validation_samples": 4, "output": str(out), "seed": 3}
    c.update(kw)
    path = out.parent / (out.name + ".json")
    path.write_text(json.dumps(c))
    return str(path)


@pytest.mark.parametrize("loss_kind,line_search", [("potential", False), ("log_gap", False), ("log_gap", True),
                                                        ("log_gap", 0.5)])
def test_a_few_iterations_lower_the_loss(dataset, tmp_path, loss_kind, line_search):
    c = train.load_config(config(dataset, tmp_path / "run", iterations=30, batch_size=4, loss=loss_kind,
                                 loss_line_search=line_search), {})
    c["seed"] = 3
    net = train.make_net(c)
    trajectories = data.load_trajectories(dataset)
    stats = data.feature_statistics(net, trajectories)
    for name, value in zip(("node_mean", "node_std", "edge_mean", "edge_std"), stats):
        getattr(net, name).copy_(value)
    batch = train.batch_indices(c, 0, trajectories, 1)  # a fixed tiny batch
    loss_of = lambda: float(sum(train.sample_loss(net, c, trajectories[i], f, s) for i, f, s in batch))
    before = loss_of()
    opt = torch.optim.Adam(net.parameters(), lr=3e-3)
    for _ in range(30):
        opt.zero_grad()
        loss = sum(train.sample_loss(net, c, trajectories[i], f, s) for i, f, s in batch)
        loss.backward()
        opt.step()
    after = loss_of()
    assert after < before - 1e-3 * abs(before), (before, after)


def test_the_learning_rate_decays_by_a_cosine_from_first_to_final(dataset, tmp_path):
    c = train.load_config(config(dataset, tmp_path / "run", iterations=100, learning_rate=1e-3,
                                 learning_rate_final=1e-5), {})
    rates = [train.learning_rate(c, i) for i in range(101)]
    assert rates[0] == pytest.approx(1e-3) and rates[100] == pytest.approx(1e-5)
    assert rates[50] == pytest.approx(0.5 * (1e-3 + 1e-5))
    assert all(a > b for a, b in zip(rates, rates[1:]))
    constant = train.load_config(config(dataset, tmp_path / "run2", learning_rate=1e-3), {})
    assert train.learning_rate(constant, 7) == 1e-3


def test_with_a_time_budget_the_cosine_runs_over_the_minutes(dataset, tmp_path):
    c = train.load_config(config(dataset, tmp_path / "run", iterations=10 ** 6, learning_rate=1e-3,
                                 learning_rate_final=1e-5, minutes=2), {})
    assert train.learning_rate(c, 5, seconds=0) == pytest.approx(1e-3)
    assert train.learning_rate(c, 5, seconds=60) == pytest.approx(0.5 * (1e-3 + 1e-5))
    assert train.learning_rate(c, 5, seconds=500) == pytest.approx(1e-5)


def test_a_time_budget_stops_the_run_with_its_weights_and_checkpoint(dataset, tmp_path):
    c = train.load_config(config(dataset, tmp_path / "run", iterations=10 ** 6, checkpoint_every=10 ** 6,
                                 validate_every=10 ** 6, minutes=0.03), {})
    start = time.time()
    _, rows, gap = train.train(c, log=lambda line: None)
    assert 1.8 <= rows[-1]["seconds"] < 60 and time.time() - start < 120
    assert len(rows) < 10 ** 6 and rows[-1]["gap_median"] == gap[0] and gap[2] > 0
    state = torch.load(str(tmp_path / "run" / "checkpoint.pt"))
    assert state["iteration"] == len(rows)
    _impulse.validate_weights(str(tmp_path / "run" / "weights.h5"))


def test_the_noise_can_be_relative_to_the_edge_length(dataset, tmp_path):
    traj = data.load_trajectories(dataset)[0]
    absolute = train.load_config(config(dataset, tmp_path / "a"), {})
    relative = train.load_config(config(dataset, tmp_path / "r", noise={"sigma_per_edge_length": 0.01}), {})
    assert train.noise_sigma(absolute["noise"], traj) == 6e-4
    assert traj.mean_edge_length > 0.01
    assert train.noise_sigma(relative["noise"], traj) == pytest.approx(0.01 * traj.mean_edge_length)
    x = traj.x[0]
    noised = data.add_noise(x, traj, np.random.default_rng(0), train.noise_sigma(relative["noise"], traj), 0.0, 0.0)
    assert np.std(noised - x) == pytest.approx(0.01 * traj.mean_edge_length, rel=0.2)


def test_the_stiffness_aware_loss_scale_divides_by_the_elastic_term_too(dataset, tmp_path):
    traj = data.load_trajectories(dataset)[0]
    b = traj.model["bodies"][0]
    expected_ratio = b["youngs_modulus"] / b["density"] * traj.model["dt"] ** 2 / traj.mean_edge_length ** 2
    assert traj.stiffness_ratio == pytest.approx(expected_ratio) and traj.stiffness_ratio > 0.01
    inertia = train.load_config(config(dataset, tmp_path / "a"), {})
    stiff = train.load_config(config(dataset, tmp_path / "s", loss_scale="inertia_and_stiffness"), {})
    net = train.make_net(inertia)
    s = train.prepare_sample(net, inertia, traj, 2, 11)
    x_pred = torch.as_tensor(s.x_m) + 1e-3
    ratio = float(train.prediction_loss(inertia, s, x_pred) / train.prediction_loss(stiff, s, x_pred))
    assert ratio == pytest.approx(1.0 + expected_ratio, rel=1e-9)
    with pytest.raises(SystemExit, match="loss_scale: expected 'inertia' or 'inertia_and_stiffness'"):
        train.load_config(config(dataset, tmp_path / "x", loss_scale="stiffness"), {})


def test_an_unknown_loss_is_an_error_naming_the_config(dataset, tmp_path):
    path = config(dataset, tmp_path / "run", loss="l2")
    with pytest.raises(SystemExit, match="loss: expected 'potential' or 'log_gap'"):
        train.load_config(path, {})


def test_a_line_search_weight_mixes_the_searched_and_the_predicted_losses(dataset, tmp_path):
    """loss_line_search = w: w L(searched point) + (1 - w) L(prediction); an
    overshooting prediction (twice the IE step) is searched to a lower loss."""
    traj = data.load_trajectories(dataset)[0]
    configs = {w: train.load_config(config(dataset, tmp_path / f"w{i}", loss="log_gap", loss_line_search=w), {})
               for i, w in enumerate((False, True, 0.25))}
    s = train.prepare_sample(train.make_net(configs[False]), configs[False], traj, 2, 11)
    x_ie = traj.problem.solve(s.t, s.x, s.v, 1e-9)[1]
    x_pred = torch.as_tensor(s.x_m + 2.0 * (np.asarray(x_ie) - s.x_m))
    plain, searched, mixed = (float(train.prediction_loss(configs[w], s, x_pred)) for w in (False, True, 0.25))
    assert searched < plain - 1.0, (plain, searched)
    assert mixed == pytest.approx(0.25 * searched + 0.75 * plain, rel=1e-9)
    with pytest.raises(SystemExit, match=r"loss_line_search: expected true, false or a weight in \[0, 1\]"):
        train.load_config(config(dataset, tmp_path / "bad", loss_line_search=1.5), {})


def test_training_run_writes_checkpoint_log_plot_and_weights_and_resumes(dataset, tmp_path):
    cfg = config(dataset, tmp_path / "run", iterations=4, checkpoint_every=2, validate_every=4, progress_every=1)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.join(ROOT, "python"), os.path.join(ROOT, "build", "python")]))
    subprocess.run([sys.executable, "-m", "impulse.train", "--config", cfg], check=True, env=env)
    out = tmp_path / "run"
    for name in ("checkpoint.pt", "log.csv", "loss.png", "weights.h5"):
        assert (out / name).exists(), name
    assert open(out / "loss.png", "rb").read(8) == b"\x89PNG\r\n\x1a\n"
    _impulse.validate_weights(str(out / "weights.h5"))
    w = load_weights(str(out / "weights.h5"))
    assert w.recipe["trained"] and w.ranges["dt"] == [0.02, 0.02]
    r = subprocess.run([sys.executable, "-m", "impulse.train", "--config", cfg, "--resume", "--iterations", "6"],
                       check=True, env=env, capture_output=True, text=True)
    assert "resumed" in r.stdout + r.stderr
    # Progress on long runs: a line per progress_every iterations, counted across the resume.
    assert "iteration 5/6: loss " in r.stdout and "s/iteration, about" in r.stdout
    rows = open(out / "log.csv").read().strip().splitlines()
    assert len(rows) == 1 + 6
    seconds = [float(r.split(",")[-1]) for r in rows[1:]]
    assert seconds == sorted(seconds)  # training time carries on across the resume
    # The held-out rollout check runs the exported weights on the held-out trajectory.
    from impulse import heldout_rollout
    heldout_rollout.main(["--config", cfg, "--weights", str(out / "weights.h5"), "--steps", "5",
                          "--json", str(tmp_path / "rollouts.json")])
    results = json.loads((tmp_path / "rollouts.json").read_text())
    assert len(results) == 1 and results[0]["steps"] == 5 and results[0]["trajectory"] == 2
    assert results[0]["finite"] and results[0]["max_kinetic_ratio"] > 0 and results[0]["max_size_ratio"] > 0.5
    # --only picks held-out trajectories by index and refuses one that is not held out.
    heldout_rollout.main(["--config", cfg, "--weights", str(out / "weights.h5"), "--steps", "2", "--only", "2",
                          "--json", str(tmp_path / "only.json")])
    assert [r["trajectory"] for r in json.loads((tmp_path / "only.json").read_text())] == [2]
    with pytest.raises(SystemExit, match=r"--only: \[0\] not among the held-out trajectories \[2\]"):
        heldout_rollout.main(["--config", cfg, "--weights", str(out / "weights.h5"), "--only", "0"])


def test_two_process_training_matches_one_process_with_the_doubled_batch(dataset, tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.join(ROOT, "python"), os.path.join(ROOT, "build", "python")]),
               OMP_NUM_THREADS="1")
    single = config(dataset, tmp_path / "single", batch_size=4, iterations=3, validate_every=3)
    subprocess.run([sys.executable, "-m", "impulse.train", "--config", single], check=True, env=env)
    double = config(dataset, tmp_path / "ddp", batch_size=2, iterations=3, validate_every=3)
    subprocess.run([sys.executable, "-m", "impulse.launch", "--nproc_per_node=2", "--config", double],
                   check=True, env=env)
    a = load_weights(str(tmp_path / "single" / "weights.h5")).state_dict()
    b = load_weights(str(tmp_path / "ddp" / "weights.h5")).state_dict()
    moved = 0.0
    for k in a:
        assert torch.allclose(a[k], b[k], rtol=1e-4, atol=1e-6), k
    init = train.make_net(train.load_config(single, {}))
    assert any(not torch.allclose(a[k], v) for k, v in init.state_dict().items() if "mean" not in k and "std" not in k)


def test_dataset_weights_draw_from_the_weighted_dataset(dataset, tmp_path):
    # Two copies of the dataset; weight 0 on the first: every sample is from the second.
    import shutil
    second = str(tmp_path / "second.h5")
    shutil.copy(dataset, second)
    c = train.load_config(config(dataset, tmp_path / "run", datasets=[dataset, second], dataset_weights=[0, 1],
                                 batch_size=16), {})
    trajectories = [t for p in c["datasets"] for t in data.load_trajectories(p)]
    drawn = {trajectories[i].path for it in range(5) for i, _, _ in train.batch_indices(c, it, trajectories, 1)}
    assert drawn == {os.path.abspath(second)}
    # Equal weights draw from both; no weights is uniform over trajectories.
    c["dataset_weights"] = [1, 1]
    drawn = {trajectories[i].path for it in range(5) for i, _, _ in train.batch_indices(c, it, trajectories, 1)}
    assert len(drawn) == 2
    for bad in ([1], [-1, 2], [0, 0], "pinned"):
        with pytest.raises(SystemExit, match="dataset_weights"):
            train.load_config(config(dataset, tmp_path / "bad", datasets=[dataset, second], dataset_weights=bad), {})


def trained_tiny_net(c, trajectories):
    net = train.make_net(c)
    for name, value in zip(("node_mean", "node_std", "edge_mean", "edge_std"), data.feature_statistics(net, trajectories)):
        getattr(net, name).copy_(value)
    if net.kind == "momentum-gnn":
        with torch.no_grad():  # large enough outputs that a step differs visibly from the momentum step
            for layer in net.layers:
                layer.stretch.output.weight.mul_(100.0)
    return net


def test_own_rollout_starts_where_the_networks_own_steps_lead(dataset, tmp_path):
    from impulse.stepping import TorchStepper
    c = train.load_config(config(dataset, tmp_path / "run", rollout_steps=3), {})
    trajectories = data.load_trajectories(dataset)
    net = trained_tiny_net(c, trajectories)
    traj, frame = trajectories[0], 1
    t0, x0, v0 = train.own_rollout(net, c, traj, frame, 0)
    assert t0 == traj.times[frame] and np.array_equal(x0, traj.x[frame])
    t, x, v = train.own_rollout(net, c, traj, frame, 2)
    stepper = TorchStepper(net, traj.problem, velocity_projection=True)
    s = (traj.times[frame], traj.x[frame], traj.v[frame])
    for _ in range(2):
        s = stepper.step(*s)
    assert t == pytest.approx(s[0]) and np.abs(x - s[1]).max() < 1e-12 and np.abs(v - s[2]).max() < 1e-9
    # The network's rollout is not the reference's: the state differs from dataset frame 3.
    assert np.abs(x - traj.x[frame + 2]).max() > 1e-6
    # And a training sample with rollout_steps runs (its loss is finite).
    assert np.isfinite(float(train.sample_loss(net, c, traj, frame, 7)))


def test_warmup_ramps_the_learning_rate_up_linearly(dataset, tmp_path):
    c = train.load_config(config(dataset, tmp_path / "run", iterations=100, learning_rate=1e-3,
                                 learning_rate_final=1e-5, warmup_iterations=10), {})
    assert train.learning_rate(c, 0) == pytest.approx(0.1 * 1e-3, rel=1e-3)
    assert train.learning_rate(c, 4) == pytest.approx(0.5 * 1e-3, rel=1e-2)
    assert train.learning_rate(c, 50) == pytest.approx(0.5 * (1e-3 + 1e-5))


def test_per_dataset_validation_split_holds_out_each_datasets_tail(dataset, tmp_path):
    import shutil
    second = str(tmp_path / "second.h5")
    shutil.copy(dataset, second)
    trajectories = [t for p in (dataset, second) for t in data.load_trajectories(p)]
    _, tail = train.split_held_out(trajectories, 0.34)
    assert [(os.path.basename(t.path), t.index) for t in tail] == [("second.h5", 1), ("second.h5", 2)]
    kept, held = train.split_held_out(trajectories, 0.34, per_dataset=True)
    assert [(os.path.basename(t.path), t.index) for t in held] == [("tiny.h5", 2), ("second.h5", 2)]
    assert len(kept) == 4 and not set(map(id, kept)) & set(map(id, held))
    with pytest.raises(SystemExit, match="validation_split"):
        train.load_config(config(dataset, tmp_path / "bad", validation_split="random"), {})


def test_validation_reports_each_datasets_gaps_from_the_same_samples(dataset, tmp_path):
    import shutil
    second = str(tmp_path / "second.h5")
    shutil.copy(dataset, second)
    trajectories = [t for p in (dataset, second) for t in data.load_trajectories(p)]
    c = train.load_config(config(dataset, tmp_path / "run"), {})
    net = train.make_net(c)
    per_dataset = {}
    overall = train.validate(net, trajectories, 12, c=c, per_dataset=per_dataset)
    assert set(per_dataset) == {dataset, second}
    assert sum(n for _, _, n in per_dataset.values()) == overall[2] > 0
    pairs = train.validation_gaps(net, trajectories, 12, c=c)
    pooled = [g for _, g in pairs]
    triples = train.validation_gaps(net, trajectories, 12, c=c, with_trajectory=True)
    assert [(p, g) for p, g, _ in triples] == pairs
    assert {i for _, _, i in triples} <= {t.index for t in trajectories} and len({i for _, _, i in triples}) > 1
    assert overall[0] == pytest.approx(float(np.median(pooled)))
    assert train.validate(net, trajectories, 12, c=c)[:2] == overall[:2]  # the same samples without the breakdown


@pytest.mark.parametrize("key,feature,mean", [("volume_ratio", "min_volume_ratio_momentum_step", 1.0),
                                              ("volume_factor", "log10_edge_volume_factor", -0.05)])
def test_init_from_a_network_without_an_optional_input_starts_identical(dataset, tmp_path, key, feature, mean):
    from impulse.weights import save_weights
    trajectories = data.load_trajectories(dataset)
    plain_c = train.load_config(config(dataset, tmp_path / "plain"), {})
    plain = trained_tiny_net(plain_c, trajectories)
    plain.ranges = data.trained_ranges(trajectories)
    save_weights(str(tmp_path / "plain.h5"), plain)
    c = train.load_config(config(dataset, tmp_path / "run", **{key: True}, init_from=str(tmp_path / "plain.h5")), {})
    net = train.make_net(c)
    train.initialize_from(net, c["init_from"], trajectories)
    assert net.edge_features[-1] == feature
    assert float(net.edge_std[-1]) > 0 and float(net.edge_mean[-1]) == pytest.approx(mean, abs=0.2)
    traj, f = trajectories[1], 2
    x_m = traj.problem.momentum_step(traj.times[f], traj.x[f], traj.v[f])
    a = train.predict(plain, traj, traj.times[f], traj.x[f], traj.v[f], x_m)
    b = train.predict(net, traj, traj.times[f], traj.x[f], traj.v[f], x_m)
    assert float((a - torch.as_tensor(x_m)).abs().max()) > 1e-6
    assert float((a - b).abs().max()) == 0.0
    # The new inputs are trainable: their weights get a gradient.
    loss = train.sample_loss(net, c, traj, f, 3)
    loss.backward()
    assert float(net.edge_encoder.hidden.weight.grad[:, -1].abs().max()) > 0
    with pytest.raises(SystemExit, match=key):
        train.load_config(config(dataset, tmp_path / "bad", model="mgn", **{key: True}), {})


@pytest.mark.parametrize("model", ["momentum-gnn", "mgn"])
def test_init_from_fewer_layers_starts_identical(dataset, tmp_path, model):
    """Depth growth (impulse.depth_growth): a 2-layer file into a 4-layer network
    predicts the same step, and the added layers get a gradient."""
    from impulse.weights import save_weights
    trajectories = data.load_trajectories(dataset)
    small = trained_tiny_net(train.load_config(config(dataset, tmp_path / "small", model=model), {}), trajectories)
    small.ranges = data.trained_ranges(trajectories)
    save_weights(str(tmp_path / "small.h5"), small)
    c = train.load_config(config(dataset, tmp_path / "run", model=model, layers=4, init_from=str(tmp_path / "small.h5")), {})
    net = train.make_net(c)
    train.initialize_from(net, c["init_from"], trajectories)
    traj, f = trajectories[1], 2
    x_m = traj.problem.momentum_step(traj.times[f], traj.x[f], traj.v[f])
    a = train.predict(small, traj, traj.times[f], traj.x[f], traj.v[f], x_m)
    b = train.predict(net, traj, traj.times[f], traj.x[f], traj.v[f], x_m)
    assert float((a - torch.as_tensor(x_m)).abs().max()) > 1e-6
    assert float((a - b).abs().max()) < 1e-12
    loss = train.sample_loss(net, c, traj, f, 3)
    loss.backward()
    for layer in net.layers[2:]:  # what each added layer learns first (impulse.depth_growth)
        first = layer.stretch.output.weight if model == "momentum-gnn" else layer.node.norm.weight
        assert float(first.grad.abs().max()) > 0
    deeper = str(tmp_path / "deeper.h5")
    save_weights(deeper, net)
    c2 = train.load_config(config(dataset, tmp_path / "back", model=model, layers=2, init_from=deeper), {})
    with pytest.raises(SystemExit, match="4 layers, this network 2"):
        train.initialize_from(train.make_net(c2), c2["init_from"], trajectories)


@pytest.mark.parametrize("model,rest_anchored,latent", [("momentum-gnn", False, 16), ("momentum-gnn", True, 24),
                                                        ("mgn", False, 16)])
def test_init_from_a_narrower_network_starts_identical(dataset, tmp_path, model, rest_anchored, latent):
    """Width growth (impulse.width_growth): a latent-8 file into a latent-16 or
    -24 network predicts the same step up to float rounding, and the copies of
    a unit get different gradients, so they can part."""
    from impulse.weights import save_weights
    trajectories = data.load_trajectories(dataset)
    extra = {"rest_anchored": True} if rest_anchored else {}
    narrow = trained_tiny_net(train.load_config(config(dataset, tmp_path / "narrow", model=model, **extra), {}),
                              trajectories)
    narrow.ranges = data.trained_ranges(trajectories)
    save_weights(str(tmp_path / "narrow.h5"), narrow)
    c = train.load_config(config(dataset, tmp_path / "run", model=model, latent=latent,
                                 init_from=str(tmp_path / "narrow.h5"), **extra), {})
    net = train.make_net(c)
    train.initialize_from(net, c["init_from"], trajectories)
    assert net.latent == latent
    traj, f = trajectories[1], 2
    x_m = torch.as_tensor(traj.problem.momentum_step(traj.times[f], traj.x[f], traj.v[f]))
    a = train.predict(narrow, traj, traj.times[f], traj.x[f], traj.v[f], x_m.numpy())
    b = train.predict(net, traj, traj.times[f], traj.x[f], traj.v[f], x_m.numpy())
    correction = float((a - x_m).abs().max())
    assert correction > 1e-6
    assert float((a - b).abs().max()) <= 1e-4 * correction  # float32 rounding of the split sums
    loss = train.sample_loss(net, c, traj, f, 3)
    loss.backward()
    grad = net.layers[0].edge.hidden.weight.grad  # rows k and k + 8 are copies of one unit
    assert float(grad.abs().max()) > 0
    assert float((grad[:8] - grad[8:16]).abs().max()) > 1e-3 * float(grad.abs().max())
    c_bad = train.load_config(config(dataset, tmp_path / "bad", model=model, latent=12,
                                     init_from=str(tmp_path / "narrow.h5"), **extra), {})
    with pytest.raises(SystemExit, match="not a multiple"):
        train.initialize_from(train.make_net(c_bad), c_bad["init_from"], trajectories)


@pytest.fixture(scope="module")
def grounded(make_dataset):
    return make_dataset("grounded", {
        "kind": "solid", "trajectories": 2, "seed": 3, "dt": 0.01, "steps": 12, "record_every": 1,
        "size_x": [0.1, 0.15], "size_y": [0.1, 0.15], "size_z": [0.1, 0.15], "resolution": [0.05, 0.06],
        "ie_tolerance": 1e-8, "max_speed": 0.0, "max_spin": 0.0, "affine_amplitude": 0.0,
        "gravity": [0, -9.81, 0], "ground": {"drop_height": [0.002, 0.004], "friction": 0.2}})


def test_the_loss_after_contact_passes_tangential_gradients_and_blocks_normal_ones(grounded):
    from impulse.loss import contact_after_network
    traj = data.load_trajectories(grounded)[0]
    assert traj.problem.has_contact
    f = 8
    t, x, v = traj.times[f], traj.x[f], traj.v[f]
    y0 = traj.problem.momentum_step(t, x, v)
    y0[:, 1] -= 0.004  # push everything down: the lowest vertices enter the ground
    y = torch.tensor(y0, requires_grad=True)
    s = contact_after_network(y, traj.problem, t, x, v)
    moved = np.flatnonzero(np.abs(s.detach().numpy() - y0).max(1) > 0)
    assert 0 < len(moved) < len(y0), "some vertices, not all, are in contact"
    w = torch.as_tensor(np.random.default_rng(0).normal(size=y0.shape))
    (s * w).sum().backward()
    g = y.grad.numpy()
    still = np.setdiff1d(np.arange(len(y0)), moved)
    assert np.allclose(g[still], w.numpy()[still])
    i = moved[0]  # on the plane y = 0 the normal is +y: x and z pass, y is blocked
    assert np.allclose(g[i, [0, 2]], w.numpy()[i, [0, 2]]) and g[i, 1] == pytest.approx(0.0, abs=1e-12)
    # Finite differences of the solve agree: tangential motion passes, normal motion barely does.
    h = 1e-6
    for c, expected in ((0, 1.0), (1, 0.0)):
        yp, ym = y0.copy(), y0.copy()
        yp[i, c] += h
        ym[i, c] -= h
        ds = (traj.problem.contact_after_network(t, x, v, yp)[i, c] - traj.problem.contact_after_network(t, x, v, ym)[i, c]) / (2 * h)
        assert ds == pytest.approx(expected, abs=0.05), (c, ds)


def test_loss_after_contact_trains_on_the_separated_prediction(grounded, tmp_path):
    c = train.load_config(config(grounded, tmp_path / "run", loss_after_contact=True), {})
    trajectories = data.load_trajectories(grounded)
    net = trained_tiny_net(c, trajectories)
    with_contact = train.sample_loss(net, c, trajectories[0], 8, 1)
    c["loss_after_contact"] = False
    without = train.sample_loss(net, c, trajectories[0], 8, 1)
    assert np.isfinite(float(with_contact)) and float(with_contact) != float(without)
    with_contact.backward()
    assert any(float(p.grad.abs().max()) > 0 for p in net.parameters() if p.grad is not None)


def test_the_batch_potential_matches_one_sample_at_a_time(dataset):
    p = _impulse.StepProblem.from_dataset(dataset, 1)
    d = _impulse.read_dataset(dataset)["trajectories"][1]
    rng = np.random.default_rng(2)
    frames = [0, 2, 4]
    t = [d["times"][f] for f in frames]
    x = np.stack([np.asarray(d["x"][f]) for f in frames])
    v = np.stack([np.asarray(d["v"][f]) for f in frames])
    y = np.stack([p.momentum_step(t[k], x[k], v[k]) for k in range(3)]) + 1e-3 * rng.normal(size=x.shape)
    values, grads = p.potential_and_gradient_batch(t, x, v, y)
    assert values.shape == (3,) and grads.shape == x.shape
    for k in range(3):
        value, grad = p.potential_and_gradient(t[k], x[k], v[k], y[k])
        assert values[k] == value and np.array_equal(grads[k], grad)
        assert np.abs(grads[k]).max() > 0
    assert len(set(values.tolist())) == 3
    with pytest.raises(ValueError, match=r"candidates must be \(3, "):
        p.potential_and_gradient_batch(t, x, v, y[:2])


def test_datasets_written_from_python_read_back_the_same(grounded, tmp_path):
    d = _impulse.read_dataset(grounded)
    out = str(tmp_path / "copy.h5")
    _impulse.write_dataset(out, d)
    e = _impulse.read_dataset(out)
    assert e["kind"] == d["kind"] and e["seed"] == d["seed"] and len(e["trajectories"]) == 2
    for a, b in zip(d["trajectories"], e["trajectories"]):
        assert a["index"] == b["index"] and a["ground"] == b["ground"] and a["ground"] is not None
        for key in ("rest_positions", "masses", "tets", "x", "v", "times"):
            assert np.array_equal(np.asarray(a[key]), np.asarray(b[key])), key
    assert _impulse.StepProblem.all_from_dataset(out)[0].has_contact
    assert not os.path.exists(out + ".parts")


def test_trajectories_written_from_python_read_back_and_open_in_impulse_info(tmp_path):
    scene_path = tmp_path / "cube.json"
    scene_path.write_text(json.dumps({"time": {"dt": 0.01, "steps": 3}, "gravity": [0, -9.81, 0],
                                      "bodies": [{"type": "solid", "mesh": {"primitive": "box", "size": [0.2, 0.2, 0.2],
                                                                            "resolution": 0.1}}]}))
    scene = _impulse.load_scene(str(scene_path))
    ie = _impulse.make_stepper("ie")
    t, x, v = 0.0, np.asarray(scene.x0), np.asarray(scene.v0)
    times, xs, vs = [t], [x], [v]
    for _ in range(3):
        t, x, v = ie.step(scene, t, x, v)
        times.append(t), xs.append(x), vs.append(v)
    out = str(tmp_path / "trajectory.h5")
    _impulse.write_trajectory(out, scene, times, xs, vs, stepper="ie")
    back = _impulse.read_trajectory(out)
    assert list(back["times"]) == times and back["attributes"]["stepper"] == "ie"
    assert np.array_equal(np.asarray(back["positions"][3]), xs[3])
    assert np.abs(xs[3] - xs[0]).max() > 1e-4  # it fell
    assert subprocess.run([IMPULSE, "info", out], capture_output=True).returncode == 0
    with pytest.raises(ValueError, match="one entry per frame"):
        _impulse.write_trajectory(str(tmp_path / "bad.h5"), scene, times, xs[:2], vs)


def test_launched_trainers_get_one_blas_thread_and_tcmalloc_after_any_preload():
    from impulse import threads
    env = threads.trainer_environment({"LD_PRELOAD": "/lib/first.so", "PATH": "/bin"})
    assert env["OPENBLAS_NUM_THREADS"] == "1" and env["PATH"] == "/bin"
    if os.path.exists(threads.TCMALLOC):  # installed by tools/setup.sh
        assert env["LD_PRELOAD"] == "/lib/first.so " + threads.TCMALLOC
        assert threads.trainer_environment(env)["LD_PRELOAD"] == env["LD_PRELOAD"]  # not added twice
    else:
        assert env["LD_PRELOAD"] == "/lib/first.so"
    assert threads.single_threaded_blas() >= 1  # Debian's OpenBLAS is what numpy and PyTorch call here


def test_the_weight_average_folds_each_step_in_with_its_decay():
    from impulse.weight_average import WeightAverage
    net = torch.nn.Linear(3, 2)
    start = [p.detach().clone() for p in net.parameters()]
    average = WeightAverage(net, 0.9)
    with torch.no_grad():
        for p in net.parameters():
            p.add_(1.0)
    average.update(net)
    for a, s in zip(average.net.parameters(), start):
        assert torch.allclose(a, s + 0.1)  # 0.9 s + 0.1 (s + 1)
    with pytest.raises(ValueError, match=r"weight_average_decay must be in \(0, 1\)"):
        WeightAverage(net, 1.0)


def test_with_a_weight_average_the_run_exports_and_resumes_the_average(dataset, tmp_path):
    c = train.load_config(config(dataset, tmp_path / "run", iterations=3, checkpoint_every=3, validate_every=3,
                                 learning_rate=1e-3, weight_average_decay=0.5), {})
    averaged, rows, _ = train.train(c, log=lambda line: None)
    state = torch.load(str(tmp_path / "run" / "checkpoint.pt"))
    raw = state["net"]
    name = next(k for k in state["average"] if k.endswith("weight"))
    assert not torch.equal(state["average"][name], raw[name])  # the average lags the raw parameters
    assert torch.equal(averaged.state_dict()[name], state["average"][name])
    exported = load_weights(str(tmp_path / "run" / "weights.h5")).state_dict()
    assert torch.allclose(exported[name].float(), state["average"][name].float())
    resumed, _, _ = train.train(dict(c, iterations=4), resume=True, log=lambda line: None)
    after = torch.load(str(tmp_path / "run" / "checkpoint.pt"))
    assert after["iteration"] == 4
    expected = 0.5 * state["average"][name] + 0.5 * after["net"][name]
    assert torch.allclose(after["average"][name], expected)
    with pytest.raises(SystemExit, match=r"weight_average_decay: expected a number in \(0, 1\)"):
        train.load_config(config(dataset, tmp_path / "bad", weight_average_decay=2), {})


def test_best_weights_hold_the_lowest_validation_median_so_far(dataset, tmp_path):
    c = train.load_config(config(dataset, tmp_path / "run", iterations=5, validate_every=1, checkpoint_every=5,
                                 learning_rate=3e-2), {})
    _, rows, _ = train.train(c, log=lambda line: None)
    medians = [r["gap_median"] for r in rows]
    best = load_weights(str(tmp_path / "run" / "best_weights.h5")).recipe
    assert best["validation_gap_median"] == min(medians)
    assert best["iterations"] == 1 + medians.index(min(medians))
    assert torch.load(str(tmp_path / "run" / "checkpoint.pt"))["best_median"] == min(medians)


def test_heldout_gap_reports_intervals_and_trajectories_of_either_split(dataset, tmp_path, capsys):
    from impulse import heldout_gap
    from impulse.weights import save_weights
    trajectories = data.load_trajectories(dataset)
    cfg = config(dataset, tmp_path / "run", validation_fraction=0.34)
    net = trained_tiny_net(train.load_config(cfg, {}), trajectories)
    net.ranges = data.trained_ranges(trajectories)
    save_weights(str(tmp_path / "w.h5"), net)
    c = train.load_config(cfg, {})
    held = heldout_gap.heldout_gaps(c, [str(tmp_path / "w.h5")], 6, 1, bootstrap=50)[str(tmp_path / "w.h5")]
    trained = heldout_gap.heldout_gaps(c, [str(tmp_path / "w.h5")], 6, 1, states="training",
                                       bootstrap=50)[str(tmp_path / "w.h5")]
    assert {i for _, i, _, _ in held["trajectories"]} == {2}  # the last of three is held out
    assert {i for _, i, _, _ in trained["trajectories"]} == {0, 1}
    median, _, n, low, high, groups = trained["all"]
    assert n == sum(k for *_, k in trained["trajectories"]) > 0 and groups == 2 and low <= median <= high
    assert heldout_gap.main(["--config", cfg, "--weights", str(tmp_path / "w.h5"), "--samples", "6",
                             "--bootstrap", "20", "--per-trajectory"]) == 0
    out = capsys.readouterr().out
    assert "90 % interval" in out and "tiny.h5 #2: median" in out
    with pytest.raises(ValueError, match="states must be one of"):
        heldout_gap.heldout_gaps(c, [str(tmp_path / "w.h5")], 6, 1, states="validation")


def test_step_anatomy_describes_a_state_and_names_a_missing_one(dataset, tmp_path, capsys):
    from impulse import step_anatomy
    from impulse.weights import save_weights
    trajectories = data.load_trajectories(dataset)
    cfg = config(dataset, tmp_path / "run")
    c = train.load_config(cfg, {})
    net = trained_tiny_net(c, trajectories)
    r = step_anatomy.anatomy(c, net, trajectories[0], 1)
    assert r["improvement"] > 0 and r["ie_displacement"] > 0 and r["network_displacement"] > 0
    assert -1.0 <= r["cosine"] <= 1.0 and 0.0 <= r["alpha"] <= 1.0
    assert r["gap_searched"] <= 1.0 + 1e-9  # the search never ends above the momentum step
    net.ranges = data.trained_ranges(trajectories)
    save_weights(str(tmp_path / "w.h5"), net)
    args = ["--config", cfg, "--weights", str(tmp_path / "w.h5"), "--dataset", dataset, "--trajectory", "0"]
    assert step_anatomy.main(args + ["--frames", "1"]) == 0
    assert "cosine" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="no step from frame 5"):
        step_anatomy.main(args + ["--frames", "5"])
    with pytest.raises(SystemExit, match="no trajectory 7"):
        step_anatomy.main(args[:-1] + ["7", "--frames", "1"])
