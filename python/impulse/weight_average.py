"""An exponential moving average of a network's parameters (Polyak averaging).

    average <- decay * average + (1 - decay) * parameters      after every optimizer step

Polyak and Juditsky, "Acceleration of stochastic approximation by averaging",
SIAM J. Control Optim. 30(4), 1992; the exponential form as in Adam's paper
(Kingma and Ba 2015, sec. 7.2). The averaged network is what the trainer
validates and exports when `weight_average_decay` is set: at batch 8 the raw
parameters' held-out gap medians wander by a factor of 2 from one validation to
the next (docs/training.md), and the average follows the trend of the last
about 1 / (1 - decay) iterations instead of the last step's noise.

Buffers (the feature normalization statistics) are copied, not averaged: they
are fixed for a run.
"""
import copy

import torch


class WeightAverage:
    def __init__(self, net, decay):
        if not 0.0 < decay < 1.0:
            raise ValueError(f"weight_average_decay must be in (0, 1), got {decay!r}")
        self.decay = decay
        self.net = copy.deepcopy(net.module if hasattr(net, "module") else net)
        for p in self.net.parameters():
            p.requires_grad_(False)

    @torch.no_grad()
    def update(self, net):
        """Fold the network's current parameters into the average."""
        source = net.module if hasattr(net, "module") else net
        for avg, p in zip(self.net.parameters(), source.parameters()):
            avg.mul_(self.decay).add_(p.detach(), alpha=1.0 - self.decay)
        for avg, b in zip(self.net.buffers(), source.buffers()):
            avg.copy_(b)

    def state_dict(self):
        return self.net.state_dict()

    def load_state_dict(self, state):
        self.net.load_state_dict(state)
