#!/usr/bin/python3
"""PyTorch reference test: our srmt_model forward and vjp against the same model in torch.

For both presets and every core: random weights (written by this script, loaded by both
sides), random inputs with some first-step rows, random cotangents. Compares logits, value,
new_memory, encoding and every gradient (parameters and memory/history/shared_memory) with
a float64 torch evaluation of the same float32 weights; fails on a relative error (max abs
difference over max abs value, per tensor) above 1e-4, or if torch is missing.

One case is not a test of the model: a ReLU input that lies within float32 rounding of zero
(below 1e-6 of its tensor's largest value in the float64 reference; 5 rows x 17 convolutions
x 7744 values give several at 1e-7 in a typical draw). Rounding then decides which side of the
kink the float32 model is on, and one such element moves a convolution's weight gradient by
up to 1e-3 of its scale (seen at the lifelong encoder's last block). When a case fails and its
reference has such a ReLU input, the case is drawn again with new inputs (at most twice), and
says so; a failure without one, or a failure again, fails the test.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

# The PyTorch module ships in the Python package (python/srmt_fleet/torch_srmt.py); it needs
# only torch and numpy, so it is imported here from the source tree.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python",
                                "srmt_fleet"))
import numpy as np  # noqa: E402
import torch  # noqa: E402 (a missing torch fails the test, as it should)

import torch_srmt  # noqa: E402

TOL = 1e-4


def rel_err(ours, ref):
    ours = np.asarray(ours, dtype=np.float64)
    ref = np.asarray(ref, dtype=np.float64)
    assert ours.shape == ref.shape, (ours.shape, ref.shape)
    scale = max(np.max(np.abs(ref)) if ref.size else 0.0, 1e-6)
    return float(np.max(np.abs(ours - ref)) / scale) if ref.size else 0.0


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"command failed: {' '.join(cmd)}\n{r.stderr}")


RELU_KINK = 1e-6


def check_one(exe, preset, core, tmp, rng):
    """Returns (failures, (ratio, layer)): the ReLU input nearest zero relative to its tensor."""
    w_path = os.path.join(tmp, f"w_{preset}_{core}.safetensors")
    run([exe, "init", "--preset", preset, "--core", core, "--seed", "3", "--out", w_path])
    weights, meta = torch_srmt.read_safetensors(w_path)
    cfg = json.loads(meta["srmt_model_config"])
    # Random weights of a moderate scale, so attention and LayerNorm are exercised.
    for name, w in weights.items():
        fan = w.shape[0] if w.ndim == 2 and "core_transformer" in name else (w.size // w.shape[0] if w.ndim > 1 else 1)
        scale = 0.5 if w.ndim == 1 else 1.0 / np.sqrt(max(fan, 1))
        weights[name] = (rng.standard_normal(w.shape) * scale).astype(np.float32)
        if name.endswith(".weight") and w.ndim == 1:  # LayerNorm gains around 1
            weights[name] += 1.0
    torch_srmt.write_safetensors(w_path, weights, meta)

    B, N, H, L, m = 5, 3, cfg["hidden_size"], cfg["history_len"], cfg["obs_size"]
    inputs = {
        "obs": rng.standard_normal((B, cfg["obs_channels"], m, m)).astype(np.float32),
        "memory": rng.standard_normal((B, H)).astype(np.float32),
        "history": rng.standard_normal((B, L, H)).astype(np.float32),
        "shared_memory": rng.standard_normal((B, N, H)).astype(np.float32),
        "first_step": np.array([0, 1, 0, 0, 1], dtype=np.uint8),
    }
    cot = {
        "d_logits": rng.standard_normal((B, cfg["num_actions"])).astype(np.float32),
        "d_value": rng.standard_normal((B, 1)).astype(np.float32),
        "d_new_memory": rng.standard_normal((B, H)).astype(np.float32),
    }
    i_path, c_path = os.path.join(tmp, "in.safetensors"), os.path.join(tmp, "cot.safetensors")
    o_path, g_path = os.path.join(tmp, "out.safetensors"), os.path.join(tmp, "grad.safetensors")
    torch_srmt.write_safetensors(i_path, inputs)
    torch_srmt.write_safetensors(c_path, cot)
    run([exe, "forward", "--weights", w_path, "--inputs", i_path, "--out", o_path])
    run([exe, "vjp", "--weights", w_path, "--inputs", i_path, "--cotangents", c_path, "--out", g_path])
    ours, _ = torch_srmt.read_safetensors(o_path)
    grads, _ = torch_srmt.read_safetensors(g_path)

    model = torch_srmt.ActorCritic(cfg).double().eval()
    kinks = []
    for layer, mod in model.named_modules():
        if isinstance(mod, torch.nn.ReLU):
            mod.register_forward_hook(lambda m, i, o, layer=layer: kinks.append(
                (float(i[0].abs().min() / i[0].abs().max().clamp_min(1e-300)), layer)))
    model.load_state_dict({k: torch.from_numpy(v).double() for k, v in weights.items()}, strict=True)
    t_in = {k: torch.from_numpy(v).double().requires_grad_(k in ("memory", "history", "shared_memory"))
            for k, v in inputs.items() if k != "first_step"}
    first = torch.from_numpy(inputs["first_step"]).long()
    logits, value, new_mem, enc = model(t_in["obs"], t_in["memory"], t_in["history"], t_in["shared_memory"], first)
    ref = {"logits": logits, "value": value, "new_memory": new_mem, "encoding": enc}
    loss = (logits * torch.from_numpy(cot["d_logits"]).double()).sum() + \
           (value * torch.from_numpy(cot["d_value"]).double()).sum() + \
           (new_mem * torch.from_numpy(cot["d_new_memory"]).double()).sum()
    params = dict(model.named_parameters())
    names = list(params) + ["memory", "history", "shared_memory"]
    tensors = list(params.values()) + [t_in["memory"], t_in["history"], t_in["shared_memory"]]
    tgrads = torch.autograd.grad(loss, tensors, allow_unused=True)

    worst, failures = 0.0, []
    for k, r in ref.items():
        e = rel_err(ours[k], r.detach().numpy())
        worst = max(worst, e)
        if e > TOL:
            failures.append(f"{k}: {e:.2e}")
    expected = {"grad." + n for n in names}
    if set(grads) != expected:
        failures.append(f"gradient names differ: missing {sorted(expected - set(grads))}, extra {sorted(set(grads) - expected)}")
    for n, g in zip(names, tgrads):
        g = np.zeros(tensors[names.index(n)].shape) if g is None else g.numpy()
        e = rel_err(grads["grad." + n], g)
        worst = max(worst, e)
        if e > TOL:
            failures.append(f"grad.{n}: {e:.2e}")
    print(f"{preset:10s} {core:9s} worst relative error {worst:.2e} over {len(ref)} outputs and {len(names)} gradients")
    return failures, min(kinks, default=(1.0, ""))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--srmt-model", required=True)
    ap.add_argument("--presets", default="bottleneck,lifelong")
    ap.add_argument("--cores", default="srmt,rmt,attention,empty,gru")
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for preset in a.presets.split(","):
            for core in a.cores.split(","):
                for draw in range(3):
                    fails, (ratio, layer) = check_one(a.srmt_model, preset, core, tmp, rng)
                    if not fails or ratio >= RELU_KINK or draw == 2:
                        break
                    print(f"  {preset}/{core}: a ReLU input in {layer} is {ratio:.1e} of its tensor's "
                          "scale (float32 rounding decides its side); drawing new inputs")
                failures += [f"{preset}/{core} {f}" for f in fails]
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        sys.exit(1)
    print("all outputs and gradients within", TOL)


if __name__ == "__main__":
    main()
