#!/usr/bin/python3
"""The same SRMT model in PyTorch (python/srmt_fleet/torch_srmt.py), timed like `srmt_model bench`.

Inference: eval mode, no_grad, a batch of rows (agents of envs), each row with its own copy
of its environment's shared memory (the reference computes cross-attention keys per agent).
Training: train mode (dropout), forward + backward + clip_grad_norm(4) + Adam on a minibatch.
Prints one JSON object per run with `infer_agent_steps_per_s` and `train_samples_per_s`, and
which BLAS library torch has loaded.
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python",
                                "srmt_fleet"))
import torch  # noqa: E402

import torch_srmt  # noqa: E402

PRESETS = {
    "bottleneck": dict(obs_size=5, num_filters=8, num_res_blocks=1, hidden_size=16, num_heads=4),
    "lifelong": dict(obs_size=11, num_filters=64, num_res_blocks=8, hidden_size=512, num_heads=8),
}


def rate(fn, seconds):
    """(calls per wall second, calls per CPU second of this process)."""
    fn()
    calls, t0, c0 = 0, time.perf_counter(), time.process_time()
    while True:
        fn()
        calls += 1
        el = time.perf_counter() - t0
        if calls >= 3 and el >= seconds:
            return calls / el, calls / (time.process_time() - c0)


def blas_in_use():
    with open("/proc/self/maps") as f:
        libs = {line.split()[-1] for line in f if "blas" in line.lower() and "/" in line}
    return ", ".join(sorted(libs)) or "unknown"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--preset", default="bottleneck")
    ap.add_argument("--core", default="srmt")
    ap.add_argument("--rows", type=int, default=0)
    ap.add_argument("--minibatch", type=int, default=0)
    ap.add_argument("--agents-per-env", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=2.0)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    big = a.preset == "lifelong"
    rows = a.rows or (1024 if big else 512)
    mb = a.minibatch or (1024 if big else 4096)
    agents = a.agents_per_env or (64 if big else 2)
    cfg = dict(core=a.core, obs_channels=3, history_len=8, num_actions=5,
               max_position_embeddings=16384, dropout=0.1, layer_norm_eps=1e-5, **PRESETS[a.preset])
    H, L, m = cfg["hidden_size"], cfg["history_len"], cfg["obs_size"]
    torch.manual_seed(0)
    model = torch_srmt.ActorCritic(cfg)

    def batch(n, shared_sets):
        obs = torch.randn(n, 3, m, m)
        mem, hist = torch.randn(n, H), torch.randn(n, L, H)
        shared = torch.randn(shared_sets, agents, H)
        shared = shared.repeat_interleave(n // shared_sets, 0) if shared_sets < n else shared
        return obs, mem, hist, shared, torch.zeros(n, dtype=torch.long)

    model.eval()
    ib = batch(rows, max(1, rows // agents))

    def infer():
        with torch.no_grad():
            model(*ib)

    infer_rate, infer_cpu = (r * rows for r in rate(infer, a.seconds))

    model.train()
    tb = batch(mb, mb)
    actions = torch.randint(0, 5, (mb,))
    adv, ret = torch.randn(mb), torch.randn(mb)
    opt = torch.optim.Adam(model.parameters(), lr=1e-4, eps=1e-6)

    def train():
        opt.zero_grad()
        logits, value, _, _ = model(*tb)
        dist = torch.distributions.Categorical(logits=logits)
        loss = -(dist.log_prob(actions) * adv).mean() - 0.0156 * dist.entropy().mean() + \
            0.25 * ((value.squeeze(1) - ret) ** 2).mean()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 4.0)
        opt.step()

    train_rate, train_cpu = (r * mb for r in rate(train, a.seconds))

    n = 1024
    x, y = torch.randn(n, n), torch.randn(n, n)
    peak = rate(lambda: x @ y, min(1.0, a.seconds))[0] * 2 * n ** 3 / 1e9
    print(json.dumps({"preset": a.preset, "core": a.core, "threads": a.threads, "rows": rows,
                      "minibatch": mb, "agents_per_env": agents,
                      "infer_agent_steps_per_s": round(infer_rate, 1),
                      "train_samples_per_s": round(train_rate, 1),
                      "infer_agent_steps_per_cpu_s": round(infer_cpu, 1),
                      "train_samples_per_cpu_s": round(train_cpu, 1),
                      "matmul_peak_gflops": round(peak, 2), "torch": torch.__version__,
                      "blas": blas_in_use()}))


if __name__ == "__main__":
    main()
