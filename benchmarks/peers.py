"""A PyTorch eager IQL update in CORL's layout, timed on this machine as the reference that
`benchmarks/throughput.py`'s ratios divide by.

Written here after CORL's single-file IQL (its networks, losses, optimisers and update
order), not CORL's own file: two Q networks and a V network of two hidden layers of 256, a
Gaussian policy with a tanh mean and a state-independent log std (a multivariate normal with
a diagonal scale, as CORL builds it), Adam at 3e-4 for all three with the policy's cosine
schedule,
the expectile loss on ``min Q_target - V``, the TD loss on ``r + gamma (1 - d) V(s')``, the
advantage-weighted log-likelihood with ``exp(beta A)`` clipped at 100, and Polyak averaging
of the target Q at 0.005. Batch 256 at Hopper's sizes, data already on the device as CORL's
replay buffer keeps it. Needs PyTorch (``pip install torch``), which vaco does not depend on.

    python -m benchmarks.peers --threads 2
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

OBS, ACT, BATCH, HIDDEN, N_DATA = 11, 3, 256, 256, 100_000


class CorlStyleIQL:
    """The update, built once; `timed` runs ``updates`` of them and returns the seconds."""

    def __init__(self, threads: int, seed: int = 0) -> None:
        import torch
        from torch import nn

        torch.set_num_threads(threads)
        torch.manual_seed(seed)
        self.torch_version, self.threads = torch.__version__, threads

        def mlp(n_in: int, n_out: int) -> nn.Module:
            return nn.Sequential(
                nn.Linear(n_in, HIDDEN), nn.ReLU(), nn.Linear(HIDDEN, HIDDEN), nn.ReLU(),
                nn.Linear(HIDDEN, n_out),
            )  # fmt: skip

        class Policy(nn.Module):
            def __init__(self) -> None:
                super().__init__()
                self.net = mlp(OBS, ACT)
                self.log_std = nn.Parameter(torch.zeros(ACT))

            def log_prob(self, obs: Any, act: Any) -> Any:
                mean = torch.tanh(self.net(obs))
                std = torch.exp(self.log_std.clamp(-20.0, 2.0))
                dist = torch.distributions.MultivariateNormal(mean, scale_tril=torch.diag(std))
                return dist.log_prob(act)

        q1, q2, v, pi = mlp(OBS + ACT, 1), mlp(OBS + ACT, 1), mlp(OBS, 1), Policy()
        q1_t, q2_t = mlp(OBS + ACT, 1), mlp(OBS + ACT, 1)
        q1_t.load_state_dict(q1.state_dict())
        q2_t.load_state_dict(q2.state_dict())
        for p in (*q1_t.parameters(), *q2_t.parameters()):
            p.requires_grad_(False)
        q_opt = torch.optim.Adam([*q1.parameters(), *q2.parameters()], lr=3e-4)
        v_opt = torch.optim.Adam(v.parameters(), lr=3e-4)
        pi_opt = torch.optim.Adam(pi.parameters(), lr=3e-4)
        pi_schedule = torch.optim.lr_scheduler.CosineAnnealingLR(pi_opt, 1_000_000)
        rng = np.random.default_rng(seed)
        obs = torch.tensor(rng.standard_normal((N_DATA, OBS)), dtype=torch.float32)
        act = torch.tanh(torch.tensor(rng.standard_normal((N_DATA, ACT)), dtype=torch.float32))
        rew = torch.tensor(rng.standard_normal(N_DATA), dtype=torch.float32)
        nxt = obs + 0.1 * torch.randn_like(obs)
        done = torch.zeros(N_DATA)
        gamma, tau, expectile, beta = 0.99, 0.005, 0.7, 3.0

        def update() -> None:
            idx = torch.randint(0, N_DATA, (BATCH,))
            s, a, r, s2, d = obs[idx], act[idx], rew[idx], nxt[idx], done[idx]
            sa = torch.cat([s, a], -1)
            with torch.no_grad():
                target_q = torch.min(q1_t(sa), q2_t(sa))[:, 0]
                next_v = v(s2)[:, 0]
            # V: expectile regression
            adv = target_q - v(s)[:, 0]
            weight = torch.abs(expectile - (adv < 0).float())
            v_loss = (weight * adv**2).mean()
            v_opt.zero_grad(set_to_none=True)
            v_loss.backward()
            v_opt.step()
            # Q: TD on V(s')
            target = r + gamma * (1.0 - d) * next_v
            q_loss = ((q1(sa)[:, 0] - target) ** 2).mean() + ((q2(sa)[:, 0] - target) ** 2).mean()
            q_opt.zero_grad(set_to_none=True)
            q_loss.backward()
            q_opt.step()
            # policy: advantage-weighted log-likelihood
            weights = torch.clamp(torch.exp(beta * adv.detach()), max=100.0)
            pi_loss = -(weights * pi.log_prob(s, a)).mean()
            pi_opt.zero_grad(set_to_none=True)
            pi_loss.backward()
            pi_opt.step()
            pi_schedule.step()
            with torch.no_grad():
                for net, tgt in ((q1, q1_t), (q2, q2_t)):
                    for p, pt in zip(net.parameters(), tgt.parameters(), strict=True):
                        pt.mul_(1.0 - tau).add_(p, alpha=tau)

        self.update = update
        for _ in range(20):  # warm-up
            update()

    def timed(self, updates: int) -> float:
        t0 = time.perf_counter()
        for _ in range(updates):
            self.update()
        return time.perf_counter() - t0

    def summary(self, updates: int, times: list[float]) -> dict[str, Any]:
        return {
            "case": "iql, PyTorch eager (CORL's layout)",
            "torch": self.torch_version,
            "threads": self.threads,
            "updates_per_s": updates / float(np.median(times)),
            "passes": [updates / t for t in times],
        }


def corl_style_iql(threads: int, updates: int, reps: int, seed: int = 0) -> dict[str, Any]:
    """Updates/s of the update, median of ``reps`` timed runs of ``updates``."""
    ref = CorlStyleIQL(threads, seed)
    return ref.summary(updates, [ref.timed(updates) for _ in range(reps)])


def available() -> bool:
    try:
        import torch  # noqa: F401
    except ImportError:
        return False
    return True


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--updates", type=int, default=200)
    parser.add_argument("--reps", type=int, default=5)
    args = parser.parse_args(argv)
    if not available():
        raise SystemExit("benchmarks.peers needs PyTorch: pip install torch")
    print(json.dumps(corl_style_iql(args.threads, args.updates, args.reps)))


if __name__ == "__main__":
    main()
