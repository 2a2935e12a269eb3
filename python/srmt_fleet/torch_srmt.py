"""The SRMT actor-critic in plain PyTorch, with the reference state_dict names.

A minimal re-statement of the reference model (Aloriosa/srmt `srmt/model.py` on Sample
Factory's ActorCriticSharedWeights and transformers' GPT2Block with add_cross_attention),
written for this project's tests and benchmarks; it needs neither library. Besides the
reference's whole-batch first-step rule it supports a per-row `first_step` flag by running
the two kinds of rows as separate sub-batches, which is exactly what the reference does for a
batch made only of one kind.
"""
import json
import math
import struct

import numpy as np
import torch
from torch import nn


def gelu_new(x):
    return 0.5 * x * (1.0 + torch.tanh(math.sqrt(2.0 / math.pi) * (x + 0.044715 * torch.pow(x, 3.0))))


class Conv1D(nn.Module):
    """GPT-2's Conv1D: weight (in, out), y = x W + b."""

    def __init__(self, nf, nx):
        super().__init__()
        self.weight = nn.Parameter(torch.empty(nx, nf).normal_(std=0.02))
        self.bias = nn.Parameter(torch.zeros(nf))

    def forward(self, x):
        size_out = x.size()[:-1] + (self.weight.size(-1),)
        return torch.addmm(self.bias, x.reshape(-1, x.size(-1)), self.weight).view(size_out)


class GPT2Attention(nn.Module):
    def __init__(self, hidden, heads, dropout, is_cross_attention=False):
        super().__init__()
        self.hidden, self.heads, self.head_dim = hidden, heads, hidden // heads
        self.is_cross_attention = is_cross_attention
        if is_cross_attention:
            self.c_attn = Conv1D(2 * hidden, hidden)
            self.q_attn = Conv1D(hidden, hidden)
        else:
            self.c_attn = Conv1D(3 * hidden, hidden)
        self.c_proj = Conv1D(hidden, hidden)
        self.attn_dropout = nn.Dropout(dropout)
        self.resid_dropout = nn.Dropout(dropout)

    def _split(self, x):
        b, t, _ = x.shape
        return x.view(b, t, self.heads, self.head_dim).permute(0, 2, 1, 3)

    def forward(self, hidden_states, encoder_hidden_states=None):
        if encoder_hidden_states is not None:
            query = self.q_attn(hidden_states)
            key, value = self.c_attn(encoder_hidden_states).split(self.hidden, dim=2)
        else:
            query, key, value = self.c_attn(hidden_states).split(self.hidden, dim=2)
        q, k, v = self._split(query), self._split(key), self._split(value)
        w = torch.matmul(q, k.transpose(-1, -2)) / math.sqrt(self.head_dim)
        if not self.is_cross_attention:
            t_q, t_k = q.size(-2), k.size(-2)
            causal = torch.tril(torch.ones(t_k, t_k, dtype=torch.bool))[t_k - t_q:t_k, :t_k]
            w = torch.where(causal, w, torch.tensor(torch.finfo(w.dtype).min, dtype=w.dtype))
        w = self.attn_dropout(torch.softmax(w, dim=-1))
        a = torch.matmul(w, v).permute(0, 2, 1, 3).contiguous()
        a = a.view(a.size(0), a.size(1), self.hidden)
        return self.resid_dropout(self.c_proj(a))


class GPT2MLP(nn.Module):
    def __init__(self, hidden, dropout):
        super().__init__()
        self.c_fc = Conv1D(4 * hidden, hidden)
        self.c_proj = Conv1D(hidden, 4 * hidden)
        self.dropout = nn.Dropout(dropout)

    def forward(self, x):
        return self.dropout(self.c_proj(gelu_new(self.c_fc(x))))


class GPT2Block(nn.Module):
    def __init__(self, hidden, heads, dropout, eps):
        super().__init__()
        self.ln_1 = nn.LayerNorm(hidden, eps=eps)
        self.attn = GPT2Attention(hidden, heads, dropout)
        self.ln_2 = nn.LayerNorm(hidden, eps=eps)
        self.crossattention = GPT2Attention(hidden, heads, dropout, is_cross_attention=True)
        self.ln_cross_attn = nn.LayerNorm(hidden, eps=eps)
        self.mlp = GPT2MLP(hidden, dropout)

    def forward(self, h, encoder_hidden_states=None):
        h = self.attn(self.ln_1(h)) + h
        if encoder_hidden_states is not None:
            h = h + self.crossattention(self.ln_cross_attn(h), encoder_hidden_states)
        return h + self.mlp(self.ln_2(h))


class TransformerCore(nn.Module):
    def __init__(self, cfg, use_memory, use_shared_memory):
        super().__init__()
        H = cfg["hidden_size"]
        self.use_memory, self.use_shared_memory = use_memory, use_shared_memory
        self.core_transformer = GPT2Block(H, cfg["num_heads"], cfg["dropout"], cfg["layer_norm_eps"])
        self.rnn_placeholder = nn.Linear(H, 1, bias=False)
        self.wpe = nn.Embedding(cfg["max_position_embeddings"], H)
        if use_memory:
            self.mem_head = nn.Linear(H, H, bias=False)
        self.ln_f = nn.LayerNorm(H, eps=1e-5)

    def run(self, enc, memory, history, shared, first):
        """One sub-batch whose rows are all first steps (first=True) or none."""
        x = torch.cat([history, enc.unsqueeze(1)], dim=1)
        with_mem = self.use_memory and not first
        if with_mem:
            x = torch.cat([memory.unsqueeze(1), x], dim=1)
        pos = torch.arange(0, x.size(1), dtype=torch.long).unsqueeze(0)
        h = x + self.wpe(pos)
        enc_states = shared if (with_mem and self.use_shared_memory) else None
        y = self.ln_f(self.core_transformer(h, encoder_hidden_states=enc_states))
        core_out = y[:, -1]
        if self.use_memory:
            new_mem = self.mem_head(y[:, 0] if with_mem else core_out)
        else:
            new_mem = torch.zeros_like(core_out)
        return core_out, new_mem

    def forward(self, enc, memory, history, shared, first_step):
        core_out = torch.zeros_like(enc)
        new_mem = torch.zeros_like(enc)
        for first in (True, False):
            idx = torch.nonzero(first_step == (1 if first else 0)).flatten()
            if idx.numel() == 0:
                continue
            c, m = self.run(enc[idx], memory[idx], history[idx], shared[idx], first)
            core_out = core_out.index_put((idx,), c)
            new_mem = new_mem.index_put((idx,), m)
        return core_out, new_mem


class GRUCore(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        H = cfg["hidden_size"]
        self.core = nn.GRU(H, H, 1)

    def forward(self, enc, memory, history, shared, first_step):
        h0 = memory * (1 - first_step.to(memory.dtype)).unsqueeze(1)
        x, h = self.core(enc.unsqueeze(0), h0.unsqueeze(0).contiguous())
        return x.squeeze(0), h.squeeze(0)


class ResBlock(nn.Module):
    def __init__(self, ch):
        super().__init__()
        self.res_block_core = nn.Sequential(nn.ReLU(), nn.Conv2d(ch, ch, 3, 1, 1), nn.ReLU(),
                                            nn.Conv2d(ch, ch, 3, 1, 1))

    def forward(self, x):
        return self.res_block_core(x) + x


class ResnetEncoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        F, m = cfg["num_filters"], cfg["obs_size"]
        layers = [nn.Conv2d(cfg["obs_channels"], F, 3, 1, 1)]
        layers += [ResBlock(F) for _ in range(cfg["num_res_blocks"])]
        layers.append(nn.ReLU())
        self.conv_head = nn.Sequential(*layers)
        self.extra_linear = nn.Sequential(nn.Linear(F * m * m, cfg["hidden_size"]), nn.ReLU())

    def forward(self, obs):
        x = self.conv_head(obs)
        return self.extra_linear(x.contiguous().view(x.size(0), -1))


class ActionParameterization(nn.Module):
    def __init__(self, H, A):
        super().__init__()
        self.distribution_linear = nn.Linear(H, A)


class ActorCritic(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        H, core = cfg["hidden_size"], cfg["core"]
        self.encoder = ResnetEncoder(cfg)
        if core in ("srmt", "rmt", "attention"):
            self.core = TransformerCore(cfg, core != "attention", core == "srmt")
        elif core == "gru":
            self.core = GRUCore(cfg)
        else:
            self.core = None
        self.critic_linear = nn.Linear(H, 1)
        self.action_parameterization = ActionParameterization(H, cfg["num_actions"])

    def forward(self, obs, memory, history, shared_memory, first_step):
        enc = self.encoder(obs)
        if self.core is None:
            core_out, new_mem = enc, torch.zeros_like(enc)
        else:
            core_out, new_mem = self.core(enc, memory, history, shared_memory, first_step)
        logits = self.action_parameterization.distribution_linear(core_out)
        value = self.critic_linear(core_out)
        return logits, value, new_mem, enc


# --- safetensors with the standard library and numpy ---------------------------------------
_DTYPES = {"F32": np.float32, "F64": np.float64, "U8": np.uint8, "I32": np.int32, "I64": np.int64}


def read_safetensors(path):
    with open(path, "rb") as f:
        data = f.read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n])
    meta = header.pop("__metadata__", {})
    base = 8 + n
    out = {}
    for name, e in header.items():
        b, en = e["data_offsets"]
        arr = np.frombuffer(data[base + b:base + en], dtype=_DTYPES[e["dtype"]])
        out[name] = arr.reshape(e["shape"]).copy()
    return out, meta


def write_safetensors(path, tensors, metadata=None):
    header, chunks, pos = {}, [], 0
    if metadata:
        header["__metadata__"] = metadata
    names = {v: k for k, v in _DTYPES.items()}
    for name, arr in tensors.items():
        arr = np.ascontiguousarray(arr)
        raw = arr.tobytes()
        header[name] = {"dtype": names[arr.dtype.type], "shape": list(arr.shape),
                        "data_offsets": [pos, pos + len(raw)]}
        chunks.append(raw)
        pos += len(raw)
    h = json.dumps(header).encode()
    h += b" " * ((8 - (8 + len(h)) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        for c in chunks:
            f.write(c)
