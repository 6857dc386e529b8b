"""The batched trainer (one pass over the batch's joined graph) computes the
loss and the gradients the per-sample trainer (one pass per sample) does, for
both networks and both body kinds, on a batch that mixes time steps."""
import json

import numpy as np
import pytest
import torch

from impulse import batch, data, geometry, train

SOLID = {"kind": "solid", "trajectories": 2, "seed": 5, "steps": 4, "record_every": 1,
         "size_x": [0.1, 0.2], "size_y": [0.1, 0.2], "size_z": [0.1, 0.2],
         "resolution": [0.06, 0.08], "ie_tolerance": 1e-8, "max_speed": 0.5, "max_spin": 2.0,
         "affine_amplitude": 0.2}
CLOTH = {"kind": "cloth", "trajectories": 2, "seed": 6, "steps": 4, "record_every": 1,
         "size_x": [0.3, 0.4], "size_z": [0.3, 0.4], "resolution": [0.08, 0.1],
         "thickness": [0.001, 0.001], "bend_amplitude": 0.15, "ie_tolerance": 1e-8, "max_speed": 0.5}


@pytest.fixture(scope="module")
def datasets(make_dataset):
    """Two datasets per body kind, at dt 0.02 and 0.01, so the joined batch has two time steps."""
    return {body: [make_dataset(f"{body}_{k}", dict(cfg, dt=dt)) for k, dt in enumerate((0.02, 0.01))]
            for body, cfg in (("solid", SOLID), ("shell", CLOTH))}


def fresh_run(model, body, paths):
    c = train.complete_config({"model": model, "body": body, "latent": 16, "layers": 3, "datasets": paths,
                               "batch_size": 6, "decoder_init_scale": 0.1, "seed": 2}, "batched.json")
    torch.manual_seed(1)
    net = train.make_net(c)
    trajectories = [t for p in paths for t in data.load_trajectories(p)]
    for name, value in zip(("node_mean", "node_std", "edge_mean", "edge_std"), data.feature_statistics(net, trajectories)):
        getattr(net, name).copy_(value)
    return c, net, trajectories


def loss_and_gradients(net, loss):
    net.zero_grad()
    loss.backward()
    return float(loss), {n: p.grad.clone() for n, p in net.named_parameters() if p.grad is not None}


@pytest.mark.parametrize("model", ["momentum-gnn", "mgn"])
@pytest.mark.parametrize("body", ["solid", "shell"])
def test_the_batched_loss_and_gradients_are_the_per_sample_ones(datasets, model, body):
    c, net, trajectories = fresh_run(model, body, datasets[body])
    samples = [(trajectories[i], f, s) for i, f, s in train.batch_indices(c, 0, trajectories, 1)]
    assert len({t.model["dt"] for t, _, _ in samples}) == 2, "the batch must mix the two time steps"
    assert c["rotations"] == (model == "mgn")

    per_sample, per_sample_grads = loss_and_gradients(
        net, sum(train.sample_loss(net, c, t, f, s) for t, f, s in samples) / len(samples))
    batched, batched_grads = loss_and_gradients(net, train.batch_loss(net, c, samples))

    assert abs(per_sample) > 1e-3, "the network must act: a loss of 0 is the momentum step"
    assert batched == pytest.approx(per_sample, rel=1e-5)
    # (The last layer's node MLP feeds nothing: its parameters get no gradient in either.)
    assert per_sample_grads.keys() == batched_grads.keys() and len(batched_grads) > 10
    for name, a in per_sample_grads.items():
        scale = float(a.abs().max())
        assert scale > 0, f"{name} gets a gradient"
        assert float((a - batched_grads[name]).abs().max()) <= 1e-4 * scale, name


def test_joined_graphs_offset_every_index_by_the_samples_before(datasets):
    a, b = data.load_trajectories(datasets["shell"][0])
    joined = batch.join_graphs([a.graph, b.graph])
    V, E, H = a.x[0].shape[0], a.graph["edges"].shape[0], a.graph["hinges"].shape[0]
    assert torch.equal(joined["edges"][E:], b.graph["edges"] + V)
    assert torch.equal(joined["receiver"][2 * E:], b.graph["receiver"] + V)
    assert torch.equal(joined["hinges"][H:], b.graph["hinges"] + V)
    assert torch.equal(joined["hinge_edge"][H:], b.graph["hinge_edge"] + E)
    tail = joined["edge_hinge"][E:]
    assert torch.equal(tail[b.graph["edge_hinge"] < 0], b.graph["edge_hinge"][b.graph["edge_hinge"] < 0])
    assert torch.equal(tail[b.graph["edge_hinge"] >= 0], b.graph["edge_hinge"][b.graph["edge_hinge"] >= 0] + H)
    assert (b.graph["edge_hinge"] < 0).any() and (b.graph["edge_hinge"] >= 0).any()
    tensors = batch.join_model_tensors([a.tensors, b.tensors])
    assert tensors["dt"].shape == (V + b.x[0].shape[0],)
    assert np.allclose(tensors["dt"].numpy(), a.model["dt"])


def test_joined_tets_keep_their_edge_pairs(datasets):
    a, b = data.load_trajectories(datasets["solid"][0])
    joined = batch.join_graphs([a.graph, b.graph])
    E, T, P = a.graph["edges"].shape[0], a.graph["tets"].shape[0], a.graph["edge_tet"].shape[0]
    assert T > 0 and P > 0
    assert torch.equal(joined["edge_tet"][P:], b.graph["edge_tet"] + torch.tensor([E, T]))
    assert torch.equal(joined["tets"][T:], b.graph["tets"] + a.x[0].shape[0])
    # The volume factors, prepared once per graph, are each sample's, as recomputing them on the joined graph gives.
    assert torch.equal(joined["edge_volume_factor"][E:], b.graph["edge_volume_factor"])
    assert torch.allclose(joined["edge_volume_factor"], geometry.edge_volume_factor(joined), rtol=1e-14)


def test_the_profile_times_both_trainers_phase_by_phase(datasets, tmp_path, capsys):
    from impulse import profile_training
    cfg = tmp_path / "profile.json"
    cfg.write_text(json.dumps({"model": "momentum-gnn", "body": "shell", "latent": 8, "layers": 2,
                               "datasets": datasets["shell"], "batch_size": 3}))
    assert profile_training.main(["--config", str(cfg), "--iterations", "2", "--ops", "5"]) == 0
    out = capsys.readouterr().out
    assert "per-sample trainer, momentum-gnn shell, latent 8, 2 layers, batch 3" in out
    assert "batched trainer" in out and "per-sample / batched: " in out
    for phase in ("sample", "graph", "forward", "potential", "backward", "optimizer"):
        assert f"  {phase}" in out
    assert "Self CPU" in out  # the operator table
    with pytest.raises(SystemExit, match="--iterations must be at least 1"):
        profile_training.main(["--config", str(cfg), "--iterations", "0"])
