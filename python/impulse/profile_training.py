"""Where a training iteration's time goes (docs/training.md, "Where an iteration goes").

    python3 -m impulse.profile_training --config python/configs/momentum_gnn_solid_deep.json
        [--latent 64] [--layers 12] [--batch-size 8] [--iterations 10] [--threads 2]
        [--trainer batched|per-sample] [--ops 15]

Runs `--iterations` training iterations (after one warm-up) of the config's
network on its datasets and prints the median seconds per iteration and the
share of each phase:

- sample: own rollout, noise and the momentum step (numpy, C++), per sample;
- graph: the joined graph of the batch (batched trainer only);
- forward: the network's forward pass (per-sample: with its per-sample set-up);
- potential: the C++ eq. 9 potential and gradient (StepPotential) and Phi(x_m);
- backward: autograd through the network;
- optimizer: gradient clipping and the Adam step;
- other: the rest (Python, the batch's indices).

`--ops N` also prints the N PyTorch operators with the most self CPU time
(torch.profiler), the ones to fuse or reformulate first. The network is the
config's, freshly initialized; the iteration is the trainer's (impulse.train),
timed phase by phase, so the numbers add up to the wall-clock time.
"""
import argparse
import copy as copy_module
import statistics
import sys
import time

import torch

from . import data, train


class PhaseClock:
    """Seconds spent per named phase; `with clock("forward"): ...`."""

    def __init__(self):
        self.seconds = {}

    def __call__(self, phase):
        clock = self

        class Span:
            def __enter__(self):
                self.start = time.perf_counter()

            def __exit__(self, *exc):
                clock.seconds[phase] = clock.seconds.get(phase, 0.0) + time.perf_counter() - self.start
        return Span()


def batched_iteration(net, c, opt, samples, clock):
    """One iteration of the batched trainer (train.batch_loss), phase by phase."""
    with clock("sample"):
        prepared = [train.prepare_sample(net, c, traj, f, s) for traj, f, s in samples]
    with clock("graph"):
        joined = train.join_samples(prepared, "cpu")
    with clock("forward"):
        predictions = train.predict_batch(net, prepared, joined)
    with clock("potential"):
        loss = sum(train.prediction_loss(c, s, y) for s, y in zip(prepared, predictions)) / len(prepared)
    with clock("backward"):
        loss.backward()


def per_sample_iteration(net, c, opt, samples, clock):
    """One iteration of the per-sample trainer (one graph per sample), phase by phase."""
    total = 0
    for traj, f, seed in samples:
        with clock("sample"):
            s = train.prepare_sample(net, c, traj, f, seed)
        with clock("forward"):
            y = train.predict(net, s.traj, s.t, s.x, s.v, s.x_m, s.rotation)
        with clock("potential"):
            total = total + train.prediction_loss(c, s, y)
    with clock("backward"):
        (total / len(samples)).backward()


TRAINERS = {"per-sample": per_sample_iteration, "batched": batched_iteration}
PHASES = ("sample", "graph", "forward", "potential", "backward", "optimizer")


def profile(c, trainers, iterations):
    """{trainer: (median s/iteration, {phase: median s})} over `iterations`
    iterations after a warm-up. The trainers take turns on each iteration's
    batch, each with its own copy of the network and optimizer, so that a
    slower spell of the machine falls on all of them alike."""
    trajectories = []
    for path in c["datasets"]:
        trajectories += data.load_trajectories(path)
    train_set, _ = train.split_held_out(trajectories, c["validation_fraction"])
    torch.manual_seed(c["seed"])
    net = train.make_net(c)
    for name, value in zip(("node_mean", "node_std", "edge_mean", "edge_std"), data.feature_statistics(net, train_set)):
        getattr(net, name).copy_(value)
    runs = {}
    for name in trainers:
        copy = copy_module.deepcopy(net)
        runs[name] = (copy, torch.optim.Adam(copy.parameters(), lr=c["learning_rate"]), [], [])
    for it in range(iterations + 1):  # the first is a warm-up, not counted
        samples = [(train_set[i], f, s) for i, f, s in train.batch_indices(c, it, train_set, 1)]
        for name in trainers:
            model, opt, totals, clocks = runs[name]
            clock = PhaseClock()
            start = time.perf_counter()
            opt.zero_grad()
            TRAINERS[name](model, c, opt, samples, clock)
            with clock("optimizer"):
                torch.nn.utils.clip_grad_norm_(model.parameters(), c["gradient_clip"])
                opt.step()
            if it:
                totals.append(time.perf_counter() - start)
                clocks.append(clock.seconds)
    out = {}
    for name in trainers:
        _, _, totals, clocks = runs[name]
        median = statistics.median(totals)
        phases = {p: statistics.median(cl.get(p, 0.0) for cl in clocks) for p in PHASES}
        phases["other"] = max(0.0, median - sum(phases.values()))
        out[name] = (median, phases)
    return out, net, train_set


def print_operators(net, c, trainer, train_set, count, log=print):
    from torch.profiler import ProfilerActivity, profile as torch_profile
    samples = [(train_set[i], f, s) for i, f, s in train.batch_indices(c, 10_000, train_set, 1)]
    step = TRAINERS[trainer]
    with torch_profile(activities=[ProfilerActivity.CPU]) as prof:
        step(net, c, None, samples, PhaseClock())
    log(prof.key_averages().table(sort_by="self_cpu_time_total", row_limit=count))


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.profile_training", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True)
    p.add_argument("--latent", type=int)
    p.add_argument("--layers", type=int)
    p.add_argument("--batch-size", type=int)
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--threads", type=int, help="torch.set_num_threads (default: PyTorch's)")
    p.add_argument("--trainer", choices=("both",) + tuple(TRAINERS), default="both",
                   help="both (default): the two in turn on the same batches, and their ratio")
    p.add_argument("--ops", type=int, default=0, help="also print the N operators with the most self CPU time")
    a = p.parse_args(argv)
    if a.iterations < 1:
        raise SystemExit("--iterations must be at least 1")
    if a.threads:
        torch.set_num_threads(a.threads)
    c = train.load_config(a.config, {"latent": a.latent, "layers": a.layers, "batch_size": a.batch_size})
    trainers = tuple(TRAINERS) if a.trainer == "both" else (a.trainer,)
    results, net, train_set = profile(c, trainers, a.iterations)
    for name, (median, phases) in results.items():
        print(f"{name} trainer, {c['model']} {c['body']}, latent {c['latent']}, {c['layers']} layers, "
              f"batch {c['batch_size']}, {torch.get_num_threads()} threads: {median:.3f} s/iteration "
              f"(median of {a.iterations})")
        for phase, seconds in phases.items():
            print(f"  {phase:<10} {seconds:8.4f} s  {100 * seconds / median:5.1f} %")
    if len(results) == 2:
        print(f"per-sample / batched: {results['per-sample'][0] / results['batched'][0]:.2f}")
    if a.ops:
        print_operators(net, c, trainers[-1], train_set, a.ops)
    return 0


if __name__ == "__main__":
    sys.exit(main())
