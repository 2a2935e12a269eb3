#!/usr/bin/python3
"""PyTorch reference test: the learner core against Sample Factory's loss code in torch.

The PPO loss is evaluated in float64 torch exactly as Sample Factory's Learner writes it
(log_softmax/softmax, ratio clamp, std_mean, torch.min/max, masked_select, mean), and its
gradient w.r.t. logits and values comes from torch autograd, so ties and clamps follow
torch. GAE and the returns normaliser follow rl_utils.gae_advantages,
Learner._prepare_batch and RunningMeanStdInPlace. Cases: random minibatches (with and
without invalid samples) and hand-made ones that sit on ties and clamps. Fails on any
difference above 1e-9 (PPO, double on both sides) / 1e-5 (GAE, float32 like SF), or if torch
is missing.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import torch  # a missing torch fails the test, as it should
import torch.nn.functional as F

PPO_TOL = 1e-9
GAE_TOL = 1e-5


def run(exe, what, case, tmp):
    inp, out = os.path.join(tmp, "in.json"), os.path.join(tmp, "out.json")
    with open(inp, "w") as f:
        json.dump(case, f)
    r = subprocess.run([exe, what, inp, out], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{exe} {what} failed:\n{r.stderr}")
    with open(out) as f:
        return json.load(f)


def torch_ppo(c):
    """Sample Factory's _calculate_losses for a categorical action space, in float64."""
    N, A = c["N"], c["A"]
    logits = torch.tensor(c["logits"], dtype=torch.float64).view(N, A).requires_grad_(True)
    values = torch.tensor(c["values"], dtype=torch.float64).requires_grad_(True)
    actions = torch.tensor(c["actions"], dtype=torch.long)
    old_lp = torch.tensor(c["old_log_probs"], dtype=torch.float64)
    old_logits = torch.tensor(c["old_logits"], dtype=torch.float64).view(N, A)
    old_values = torch.tensor(c["old_values"], dtype=torch.float64)
    adv = torch.tensor(c["advantages"], dtype=torch.float64)
    targets = torch.tensor(c["returns"], dtype=torch.float64)
    valids = torch.tensor(c["valids"], dtype=torch.bool)
    num_invalids = int((~valids).sum())

    def masked(x):
        return x if num_invalids == 0 else torch.masked_select(x, valids)

    log_probs = F.log_softmax(logits, dim=-1)
    probs = F.softmax(logits, dim=-1)
    log_prob_actions = torch.gather(log_probs, -1, actions.unsqueeze(-1)).view(-1)
    ratio = torch.clamp(torch.exp(log_prob_actions - old_lp), 0.05, 20.0)
    with torch.no_grad():
        adv_std, adv_mean = torch.std_mean(masked(adv))
        adv_n = (adv - adv_mean) / torch.clamp_min(adv_std, 1e-7)
    high = 1.0 + c["ppo_clip_ratio"]
    low = 1.0 / high
    policy_loss = -masked(torch.min(ratio * adv_n, torch.clamp(ratio, low, high) * adv_n)).mean()
    if c["exploration_loss_coeff"] == 0.0:
        exploration_loss = torch.zeros((), dtype=torch.float64)
    else:
        entropy = -(log_probs * probs).sum(-1)
        exploration_loss = -c["exploration_loss_coeff"] * masked(entropy).mean()
    cv = c["ppo_clip_value"]
    value_clipped = old_values + torch.clamp(values - old_values, -cv, cv)
    value_loss = torch.max((values - targets).pow(2), (value_clipped - targets).pow(2))
    value_loss = masked(value_loss).mean() * c["value_loss_coeff"]
    loss = policy_loss + exploration_loss + value_loss
    loss.backward()
    with torch.no_grad():
        kl = (probs * (log_probs - F.log_softmax(old_logits, dim=-1))).sum(-1)
        r = masked(ratio)
        return {
            "loss": loss.item(),
            "policy_loss": policy_loss.item(),
            "value_loss": value_loss.item(),
            "exploration_loss": float(exploration_loss),
            "entropy": masked(-(log_probs * probs).sum(-1)).mean().item(),
            "kl_divergence": masked(kl).mean().item(),
            "kl_divergence_max": masked(kl).max().item(),
            "fraction_clipped": ((r < low).double() + (r > high).double()).mean().item(),
            "ratio_mean": torch.abs(1.0 - r).mean().item(),
            "adv_mean": adv_mean.item(),
            "adv_std": adv_std.item(),
            "d_logits": logits.grad.view(-1).tolist(),
            "d_values": values.grad.tolist(),
        }


def random_ppo_case(rng, N, A, invalid_fraction, clip_ratio=0.2, clip_value=1.0, entropy=0.0156):
    z = rng.standard_normal((N, A))
    z_old = z + 0.5 * rng.standard_normal((N, A))
    actions = rng.integers(0, A, N)
    lp_old = z_old - np.log(np.exp(z_old).sum(-1, keepdims=True))
    old_log_probs = lp_old[np.arange(N), actions]
    valids = (rng.random(N) >= invalid_fraction).astype(np.uint8)
    valids[0] = 1
    valids[1] = 1
    # Invalid samples carry SF's safe placeholders (action 0, log-prob -1).
    actions[valids == 0] = 0
    old_log_probs[valids == 0] = -1.0
    old_values = rng.standard_normal(N)
    return {
        "N": N, "A": A, "ppo_clip_ratio": clip_ratio, "ppo_clip_value": clip_value,
        "value_loss_coeff": 0.5, "exploration_loss_coeff": entropy,
        "logits": z.ravel().tolist(), "old_logits": z_old.ravel().tolist(),
        "actions": actions.tolist(), "old_log_probs": old_log_probs.tolist(),
        "values": (old_values + 1.5 * rng.standard_normal(N)).tolist(),
        "old_values": old_values.tolist(),
        "advantages": (2.0 * rng.standard_normal(N) + 0.3).tolist(),
        "returns": rng.standard_normal(N).tolist(), "valids": valids.tolist(),
    }


def kink_ppo_case():
    """Uniform logits; ratios and values on ties (exact in floating point: ratio 1 inside
    the clip range, equal clipped/unclipped value losses) and just beside the clip bounds (a
    ratio exactly on a bound is not reproducible: exp/log differ by an ulp between libms)."""
    A = 5
    ratios = [1.0, 1.2 + 1e-9, 1.0 / 1.2 - 1e-9, 30.0, 0.01, 1.5, 0.5, 1.0]
    N = len(ratios)
    actions = [j % A for j in range(N)]
    return {
        "N": N, "A": A, "ppo_clip_ratio": 0.2, "ppo_clip_value": 1.0,
        "value_loss_coeff": 0.5, "exploration_loss_coeff": 0.0,
        "logits": [0.0] * (N * A), "old_logits": [0.0] * (N * A), "actions": actions,
        "old_log_probs": [-np.log(5.0) - np.log(r) for r in ratios],
        # (v, v_old, R): tie outside the clip range, exactly at the clip bound, plain cases.
        "values": [2.0, 1.0, -1.0, 0.5, 3.0, 0.0, -2.0, 0.25],
        "old_values": [0.0] * N,
        "returns": [1.5, 0.0, 0.0, -1.0, 3.5, 1.0, 0.0, 0.25],
        "advantages": [1.0, -2.0, 0.5, -1.0, 2.0, -0.5, 1.5, 0.0],
        "valids": [1] * N,
    }


def torch_gae(c):
    """Learner._prepare_batch (values onward) and rl_utils.gae_advantages, in float32."""
    K, T = c["K"], c["T"]
    rewards = torch.tensor(c["rewards"], dtype=torch.float32).view(K, T)
    dones = torch.tensor(c["dones"], dtype=torch.float32).view(K, T)
    time_outs = torch.tensor(c["time_outs"], dtype=torch.float32).view(K, T)
    values = torch.tensor(c["values"], dtype=torch.float32).view(K, T + 1)
    valids = torch.zeros((K, T + 1), dtype=torch.float32)
    valids[:, :-1] = torch.tensor(c["valids"], dtype=torch.float32).view(K, T)
    valids[:, -1] = valids[:, -2]
    gamma, lam = c["gamma"], c["gae_lambda"]
    norm = c.get("normalizer")
    eps, clip = 1e-5, 5.0
    if c["normalize_returns"]:
        mean = torch.tensor(norm["mean"], dtype=torch.float64)
        var = torch.tensor(norm["var"], dtype=torch.float64)
        count = torch.tensor(norm["count"], dtype=torch.float64)
        sigma = torch.sqrt(var.float() + eps)
        denorm = values.clone().clamp_(-clip, clip).mul_(sigma).add_(mean.float())
    else:
        denorm = values
    if c["value_bootstrap"]:
        rewards = rewards + gamma * denorm[:, :-1] * time_outs * dones
    r, d, v, vl = rewards.t(), dones.t(), denorm.t(), valids.t()
    deltas = (r - v[:-1]) * vl[:-1] + (1 - d) * (gamma * v[1:] * vl[1:])
    adv = torch.zeros_like(deltas)
    cumulative = torch.zeros_like(deltas[0])
    for i in reversed(range(T)):
        discount_valid = gamma * lam * vl[i] + (1 - vl[i])
        cumulative = deltas[i] + discount_valid * cumulative * (1.0 - d[i])
        adv[i] = cumulative
    adv = adv.t()
    returns = (adv + valids[:, :-1] * denorm[:, :-1]).reshape(-1)
    out = {"advantages": adv.reshape(-1).tolist()}
    if c["normalize_returns"]:
        n = returns.numel()
        mu_b, var_b = returns.double().mean(), returns.double().var()
        delta = mu_b - mean
        tot = count + n
        new_mean = mean + delta * n / tot
        new_var = (var * count + var_b * n + delta**2 * count * n / tot) / tot
        out["normalizer"] = {"mean": new_mean.item(), "var": new_var.item(), "count": tot.item()}
        s = torch.sqrt(new_var.float() + eps)
        returns = returns.sub(new_mean.float()).mul(1 / s).clamp(-clip, clip)
    out["returns"] = returns.tolist()
    return out


def random_gae_case(rng, K, T, normalize, bootstrap):
    return {
        "K": K, "T": T, "gamma": 0.9716, "gae_lambda": 0.95, "value_bootstrap": bootstrap,
        "normalize_returns": normalize,
        "normalizer": {"mean": 0.7, "var": 2.5, "count": 40.0},
        "rewards": rng.choice([0.0, -0.01, 0.005, 1.0], K * T).astype(np.float32).tolist(),
        "dones": (rng.random(K * T) < 0.15).astype(np.uint8).tolist(),
        "time_outs": (rng.random(K * T) < 0.5).astype(np.uint8).tolist(),
        "values": (3.0 * rng.standard_normal(K * (T + 1))).astype(np.float32).tolist(),
        "valids": (rng.random(K * T) < 0.85).astype(np.uint8).tolist(),
    }


def max_err(ours, ref):
    ours, ref = np.asarray(ours, dtype=np.float64), np.asarray(ref, dtype=np.float64)
    assert ours.shape == ref.shape, (ours.shape, ref.shape)
    return float(np.max(np.abs(ours - ref))) if ours.size else 0.0


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--learner-core", required=True, help="path of learner_core_cmd")
    args = p.parse_args()
    rng = np.random.default_rng(2024)
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        cases = [("kinks", kink_ppo_case())]
        for k, (n, inv) in enumerate([(64, 0.0), (64, 0.2), (257, 0.1), (3, 0.0)]):
            cases.append((f"random{k}", random_ppo_case(rng, n, 5, inv)))
        cases.append(("wide-clip", random_ppo_case(rng, 50, 5, 0.1, clip_ratio=2.0,
                                                   clip_value=0.1, entropy=0.3)))
        for name, case in cases:
            ours, ref = run(args.learner_core, "ppo", case, tmp), torch_ppo(case)
            for key, value in ref.items():
                err = max_err(ours[key], value)
                if err > PPO_TOL or not np.isfinite(err):
                    failures.append(f"ppo {name} {key}: max abs error {err:.3g}")
            print(f"ppo {name}: loss {ours['loss']:.6f} (torch {ref['loss']:.6f}), "
                  f"clipped {ours['fraction_clipped']:.3f}")
        for k, (K, T, normalize, bootstrap) in enumerate(
                [(6, 8, False, False), (6, 8, True, False), (9, 8, True, True), (4, 1, False, True)]):
            case = random_gae_case(rng, K, T, normalize, bootstrap)
            ours, ref = run(args.learner_core, "gae", case, tmp), torch_gae(case)
            for key in ("advantages", "returns"):
                err = max_err(ours[key], ref[key])
                if err > GAE_TOL:
                    failures.append(f"gae case {k} {key}: max abs error {err:.3g}")
            if normalize:
                for key in ("mean", "var", "count"):
                    err = abs(ours["normalizer"][key] - ref["normalizer"][key])
                    if err > 1e-6:
                        failures.append(f"gae case {k} normalizer.{key}: error {err:.3g}")
            print(f"gae case {k}: K={K} T={T} normalize={normalize} bootstrap={bootstrap}")
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        sys.exit(1)
    print("all learner core outputs match the torch reference")


if __name__ == "__main__":
    main()
