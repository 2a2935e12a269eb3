// SrmtModel: parameter layout (reference state_dict names), initialisation, forward, backward.
//
// Exactness-preserving shortcuts (both give the reference outputs bit-for-bit in exact
// arithmetic): the shared memory's cross-attention keys/values are computed once per set
// (environment), not once per agent; and since the single block's only used outputs are the
// memory token and the last token, everything past the self-attention keys/values runs for
// those tokens only.
#include "common/srmt/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "common/nn/attention.hpp"
#include "common/nn/conv.hpp"
#include "common/nn/gru.hpp"
#include "common/nn/layers.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/check.hpp"

namespace srmt::model {

using nn::CMapMat;
using nn::CMapRow;
using nn::MapMat;
using nn::MapRow;

namespace {

// Buffers are used from a 64-byte aligned start: Eigen's vectorised reductions (LayerNorm
// means, attention dot products) peel scalars up to an aligned address, so their rounding
// would otherwise depend on where the allocator put a buffer, i.e. on the history of calls
// and allocations; with a fixed alignment a model computes bitwise the same outputs for the
// same inputs in any process (exact resume from checkpoints relies on it).
template <typename T>
constexpr int64_t kAlignPad = 64 / int64_t(sizeof(T));

template <typename T>
T* Aligned64(std::vector<T>& v) {
  const auto addr = reinterpret_cast<uintptr_t>(v.data());
  return v.data() + ((64 - addr % 64) % 64) / sizeof(T);
}
template <typename T>
const T* Aligned64(const std::vector<T>& v) {
  return Aligned64(const_cast<std::vector<T>&>(v));
}

// Hands out consecutive slices of one buffer; a measuring pass first sizes it.
template <typename T>
struct Arena {
  std::vector<T>* buf = nullptr;
  int64_t used = 0;
  T* Take(int64_t n) {
    T* p = buf ? Aligned64(*buf) + used : nullptr;
    used += n;
    return p;
  }
};

}  // namespace

// Activations of one transformer row group (all rows with, or all without, a memory token).
template <typename T>
struct Group {
  int64_t rows = 0, T_ = 0, S = 0;  // rows, tokens, kept tokens
  T *h0, *ln1, *ln1_m, *ln1_r, *lnsel, *q, *kv, *att, *attm, *a, *ap, *apm, *h1;
  T *lnc, *lnc_m, *lnc_r, *qc, *catt, *cattm, *ca, *cp, *cpm, *h2;
  T *ln2, *ln2_m, *ln2_r, *fc, *gl, *mo, *mom, *h3, *y, *y_m, *y_r;
};

template <typename T>
struct Acts {
  T *x0, *f, *flat, *enc;
  std::vector<T*> c, r1, r2;
  Group<T> ga, gb;
  T *core_out, *memtok;
  T *gi, *gh, *gr, *gz, *gn, *hprev;
  T *logits, *value;
};

template <typename T>
struct Workspace {
  std::vector<T> act_buf, dact_buf;
  Acts<T> a, d;
  std::vector<int32_t> rows_a, rows_b, set_a;
  std::vector<T> dkvc;       // (G, N, 2H) gradient of the shared memory's keys and values
  std::vector<T> tmp;        // backward scratch
  T* grads = nullptr;        // where this worker adds parameter gradients
  std::vector<T> own_grads;  // a private gradient buffer for workers other than the first
  std::mt19937_64 rng;       // this worker's dropout stream
  int64_t n = 0;
  bool dropout = false;
};

// Offsets of every parameter in the contiguous buffer.
struct Offsets {
  int64_t conv0_w, conv0_b;
  std::vector<int64_t> rb1_w, rb1_b, rb2_w, rb2_b;
  int64_t lin_w, lin_b;
  int64_t ln1_w, ln1_b, cattn_w, cattn_b, cproj_w, cproj_b, ln2_w, ln2_b;
  int64_t xc_attn_w, xc_attn_b, xq_w, xq_b, xproj_w, xproj_b, lnx_w, lnx_b;
  int64_t fc_w, fc_b, mproj_w, mproj_b, placeholder_w, mem_head_w, lnf_w, lnf_b, wpe;
  int64_t gru_wih, gru_whh, gru_bih, gru_bhh;
  int64_t critic_w, critic_b, dist_w, dist_b;
};

namespace {

Offsets ComputeOffsets(const ModelConfig& c, nn::ParamLayout& l) {
  const int64_t F = c.num_filters, H = c.hidden_size, m = c.obs_size;
  Offsets o{};
  o.conv0_w = l.Add("encoder.conv_head.0.weight", {F, c.obs_channels, 3, 3});
  o.conv0_b = l.Add("encoder.conv_head.0.bias", {F});
  for (int i = 1; i <= c.num_res_blocks; ++i) {
    const std::string p = "encoder.conv_head." + std::to_string(i) + ".res_block_core.";
    o.rb1_w.push_back(l.Add(p + "1.weight", {F, F, 3, 3}));
    o.rb1_b.push_back(l.Add(p + "1.bias", {F}));
    o.rb2_w.push_back(l.Add(p + "3.weight", {F, F, 3, 3}));
    o.rb2_b.push_back(l.Add(p + "3.bias", {F}));
  }
  o.lin_w = l.Add("encoder.extra_linear.0.weight", {H, F * m * m});
  o.lin_b = l.Add("encoder.extra_linear.0.bias", {H});
  if (c.transformer()) {
    const std::string p = "core.core_transformer.";
    o.ln1_w = l.Add(p + "ln_1.weight", {H});
    o.ln1_b = l.Add(p + "ln_1.bias", {H});
    o.cattn_w = l.Add(p + "attn.c_attn.weight", {H, 3 * H});
    o.cattn_b = l.Add(p + "attn.c_attn.bias", {3 * H});
    o.cproj_w = l.Add(p + "attn.c_proj.weight", {H, H});
    o.cproj_b = l.Add(p + "attn.c_proj.bias", {H});
    o.ln2_w = l.Add(p + "ln_2.weight", {H});
    o.ln2_b = l.Add(p + "ln_2.bias", {H});
    o.xc_attn_w = l.Add(p + "crossattention.c_attn.weight", {H, 2 * H});
    o.xc_attn_b = l.Add(p + "crossattention.c_attn.bias", {2 * H});
    o.xq_w = l.Add(p + "crossattention.q_attn.weight", {H, H});
    o.xq_b = l.Add(p + "crossattention.q_attn.bias", {H});
    o.xproj_w = l.Add(p + "crossattention.c_proj.weight", {H, H});
    o.xproj_b = l.Add(p + "crossattention.c_proj.bias", {H});
    o.lnx_w = l.Add(p + "ln_cross_attn.weight", {H});
    o.lnx_b = l.Add(p + "ln_cross_attn.bias", {H});
    o.fc_w = l.Add(p + "mlp.c_fc.weight", {H, 4 * H});
    o.fc_b = l.Add(p + "mlp.c_fc.bias", {4 * H});
    o.mproj_w = l.Add(p + "mlp.c_proj.weight", {4 * H, H});
    o.mproj_b = l.Add(p + "mlp.c_proj.bias", {H});
    o.placeholder_w = l.Add("core.rnn_placeholder.weight", {1, H});
    if (c.has_memory_token()) o.mem_head_w = l.Add("core.mem_head.weight", {H, H});
    o.lnf_w = l.Add("core.ln_f.weight", {H});
    o.lnf_b = l.Add("core.ln_f.bias", {H});
  } else if (c.core == CoreKind::kGru) {
    o.gru_wih = l.Add("core.core.weight_ih_l0", {3 * H, H});
    o.gru_whh = l.Add("core.core.weight_hh_l0", {3 * H, H});
    o.gru_bih = l.Add("core.core.bias_ih_l0", {3 * H});
    o.gru_bhh = l.Add("core.core.bias_hh_l0", {3 * H});
  }
  o.critic_w = l.Add("critic_linear.weight", {1, H});
  o.critic_b = l.Add("critic_linear.bias", {1});
  o.dist_w = l.Add("action_parameterization.distribution_linear.weight", {c.num_actions, H});
  o.dist_b = l.Add("action_parameterization.distribution_linear.bias", {c.num_actions});
  // Last, so Adam can stop before its never-used rows.
  if (c.transformer()) o.wpe = l.Add("core.wpe.weight", {c.max_position_embeddings, H});
  return o;
}

template <typename T>
void PlanGroup(Arena<T>& ar, Group<T>& g, const ModelConfig& c, int64_t rows, int64_t Tk, int64_t S,
               bool cross, int64_t N, bool dropout) {
  const int64_t H = c.hidden_size, NH = c.num_heads;
  g.rows = rows;
  g.T_ = Tk;
  g.S = S;
  const int64_t RT = rows * Tk, RS = rows * S;
  g.h0 = ar.Take(RT * H);
  g.ln1 = ar.Take(RT * H);
  g.ln1_m = ar.Take(RT);
  g.ln1_r = ar.Take(RT);
  g.lnsel = ar.Take(RS * H);
  g.q = ar.Take(RS * H);
  g.kv = ar.Take(RT * 2 * H);
  g.att = ar.Take(rows * NH * S * Tk);
  g.attm = dropout ? ar.Take(rows * NH * S * Tk) : nullptr;
  g.a = ar.Take(RS * H);
  g.ap = ar.Take(RS * H);
  g.apm = dropout ? ar.Take(RS * H) : nullptr;
  g.h1 = ar.Take(RS * H);
  if (cross) {
    g.lnc = ar.Take(RS * H);
    g.lnc_m = ar.Take(RS);
    g.lnc_r = ar.Take(RS);
    g.qc = ar.Take(RS * H);
    g.catt = ar.Take(rows * NH * S * N);
    g.cattm = dropout ? ar.Take(rows * NH * S * N) : nullptr;
    g.ca = ar.Take(RS * H);
    g.cp = ar.Take(RS * H);
    g.cpm = dropout ? ar.Take(RS * H) : nullptr;
    g.h2 = ar.Take(RS * H);
  } else {
    g.lnc = g.lnc_m = g.lnc_r = g.qc = g.catt = g.cattm = g.ca = g.cp = g.cpm = nullptr;
    g.h2 = g.h1;
  }
  g.ln2 = ar.Take(RS * H);
  g.ln2_m = ar.Take(RS);
  g.ln2_r = ar.Take(RS);
  g.fc = ar.Take(RS * 4 * H);
  g.gl = ar.Take(RS * 4 * H);
  g.mo = ar.Take(RS * H);
  g.mom = dropout ? ar.Take(RS * H) : nullptr;
  g.h3 = ar.Take(RS * H);
  g.y = ar.Take(RS * H);
  g.y_m = ar.Take(RS);
  g.y_r = ar.Take(RS);
}

template <typename T>
void PlanActs(Arena<T>& ar, Acts<T>& a, const ModelConfig& c, int64_t n, int64_t na, int64_t nb,
              int64_t N, bool dropout) {
  const int64_t F = c.num_filters, H = c.hidden_size, mm = int64_t(c.obs_size) * c.obs_size;
  const int64_t k = c.num_res_blocks, L = c.history_len;
  a.x0 = ar.Take(n * mm * c.obs_channels);
  a.c.assign(k + 1, nullptr);
  a.r1.assign(k, nullptr);
  a.r2.assign(k, nullptr);
  for (int64_t i = 0; i <= k; ++i) a.c[i] = ar.Take(n * mm * F);
  for (int64_t i = 0; i < k; ++i) {
    a.r1[i] = ar.Take(n * mm * F);
    a.r2[i] = ar.Take(n * mm * F);
  }
  a.f = ar.Take(n * mm * F);
  a.flat = ar.Take(n * mm * F);
  a.enc = ar.Take(n * H);
  if (c.transformer()) {
    PlanGroup(ar, a.ga, c, na, L + 2, 2, c.uses_shared_memory(), N, dropout);
    PlanGroup(ar, a.gb, c, nb, L + 1, 1, false, N, dropout);
  }
  a.core_out = ar.Take(n * H);
  a.memtok = ar.Take(n * H);
  if (c.core == CoreKind::kGru) {
    a.gi = ar.Take(n * 3 * H);
    a.gh = ar.Take(n * 3 * H);
    a.gr = ar.Take(n * H);
    a.gz = ar.Take(n * H);
    a.gn = ar.Take(n * H);
    a.hprev = ar.Take(n * H);
  }
  a.logits = ar.Take(n * c.num_actions);
  a.value = ar.Take(n);
}

template <typename T>
void Plan(std::vector<T>& buf, Acts<T>& a, const ModelConfig& c, int64_t n, int64_t na, int64_t nb,
          int64_t N, bool dropout) {
  Arena<T> measure;
  PlanActs(measure, a, c, n, na, nb, N, dropout);
  if (static_cast<int64_t>(buf.size()) < measure.used + kAlignPad<T>)
    buf.resize(measure.used + kAlignPad<T>);
  Arena<T> real{&buf, 0};
  PlanActs(real, a, c, n, na, nb, N, dropout);
}

}  // namespace

nn::ParamLayout LayoutOf(const ModelConfig& config) {
  config.Validate();
  nn::ParamLayout layout;
  ComputeOffsets(config, layout);
  return layout;
}

template <typename T>
SrmtModel<T>::SrmtModel(const ModelConfig& cfg) : cfg_(cfg) {
  cfg_.Validate();
  BuildLayout();
}
template <typename T>
SrmtModel<T>::~SrmtModel() = default;
template <typename T>
SrmtModel<T>::SrmtModel(SrmtModel&&) noexcept = default;
template <typename T>
SrmtModel<T>& SrmtModel<T>::operator=(SrmtModel&&) noexcept = default;

template <typename T>
void SrmtModel<T>::BuildLayout() {
  layout_ = nn::ParamLayout();
  off_ = std::make_unique<Offsets>(ComputeOffsets(cfg_, layout_));
  params_.assign(layout_.total(), T(0));
  grads_.assign(layout_.total(), T(0));
}

template <typename T>
void SrmtModel<T>::ZeroGrads() {
  std::fill(grads_.begin(), grads_.end(), T(0));
}

template <typename T>
int64_t SrmtModel<T>::trainable_prefix() const {
  if (!cfg_.transformer()) return layout_.total();
  const int64_t unused =
      int64_t(cfg_.max_position_embeddings - (cfg_.history_len + 2)) * cfg_.hidden_size;
  return layout_.total() - unused;
}

template <typename T>
void SrmtModel<T>::InitWeights(uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int64_t H = cfg_.hidden_size;
  for (const nn::TensorInfo& t : layout_.tensors()) {
    T* w = params_.data() + t.offset;
    const std::string& n = t.name;
    const bool is_bias = n.size() >= 5 && n.compare(n.size() - 5, 5, ".bias") == 0;
    if (n.rfind("core.core.", 0) == 0) {  // torch.nn.GRU's own init, biases included
      const double a = 1.0 / std::sqrt(double(H));
      nn::uniform_init(w, t.numel, -a, a, rng);
    } else if (n == "core.wpe.weight") {
      nn::normal_init(w, t.numel, 0.0, 1.0, rng);
    } else if (n.find(".ln_") != std::string::npos || n.rfind("core.ln_f", 0) == 0) {
      std::fill_n(w, t.numel, is_bias ? T(0) : T(1));
    } else if (is_bias) {
      std::fill_n(w, t.numel, T(0));
    } else if (n.rfind("core.core_transformer.", 0) == 0) {  // GPT-2 Conv1D
      nn::normal_init(w, t.numel, 0.0, 0.02, rng);
    } else {  // nn.Conv2d / nn.Linear: orthogonal, gain 1
      nn::orthogonal_init(w, t.shape[0], t.numel / t.shape[0], 1.0, rng);
    }
  }
}

#define P(name) (params_.data() + off_->name)
#define G(name) (ws.grads + off_->name)

template <typename T>
void SrmtModel<T>::SharedKvForward(const StepBatch<T>& b) {
  const int64_t H = cfg_.hidden_size, GN = b.num_groups * b.shared_size;
  kvc_.resize(GN * 2 * H + kAlignPad<T>);
  nn::conv1d_forward(Aligned64(kvc_), b.shared_memory, params_.data() + off_->xc_attn_w,
                     params_.data() + off_->xc_attn_b, GN, H, 2 * H);
}

template <typename T>
void SrmtModel<T>::SharedKvBackward(const StepBatch<T>& b, int workers, const InputGrads<T>& ig) {
  const int64_t H = cfg_.hidden_size, GN = b.num_groups * b.shared_size;
  T* dkvc = Aligned64(ws_[0]->dkvc);
  for (int w = 1; w < workers; ++w)
    nn::MapVec<T>(dkvc, GN * 2 * H) += nn::CMapVec<T>(Aligned64(ws_[w]->dkvc), GN * 2 * H);
  SharedKvParamBackward(b, dkvc, ig);
}

template <typename T>
void SrmtModel<T>::SharedKvParamBackward(const StepBatch<T>& b, const T* dkvc,
                                         const InputGrads<T>& ig) {
  const int64_t H = cfg_.hidden_size, GN = b.num_groups * b.shared_size;
  // Into an aligned scratch, then added to grads_ (as the workers' buffers are).
  std::vector<T>& scratch = ws_[0]->own_grads;
  std::fill(scratch.begin(), scratch.end(), T(0));
  T* g = Aligned64(scratch);
  nn::conv1d_backward(ig.shared_memory, g + off_->xc_attn_w, g + off_->xc_attn_b, dkvc,
                      b.shared_memory, params_.data() + off_->xc_attn_w, GN, H, 2 * H);
  const int64_t nw = int64_t(H) * 2 * H, nb = 2 * H;
  nn::MapVec<T>(grads_.data() + off_->xc_attn_w, nw) += nn::CMapVec<T>(g + off_->xc_attn_w, nw);
  nn::MapVec<T>(grads_.data() + off_->xc_attn_b, nb) += nn::CMapVec<T>(g + off_->xc_attn_b, nb);
}

template <typename T>
void SrmtModel<T>::ChunkForward(const StepBatch<T>& b, int64_t row0, int64_t n,
                                const StepOutputs<T>& out, Workspace<T>& ws, bool dropout,
                                std::mt19937_64* rng) {
  const ModelConfig& c = cfg_;
  const int64_t C0 = c.obs_channels, m = c.obs_size, F = c.num_filters, H = c.hidden_size;
  const int64_t L = c.history_len, A = c.num_actions, NH = c.num_heads, mm = m * m;
  const int64_t N = b.shared_size;
  const double p = dropout ? c.dropout : 0.0;
  const bool drop = p > 0;
  // Split rows: with a memory token (memory cores, not first step) or without.
  ws.rows_a.clear();
  ws.rows_b.clear();
  ws.set_a.clear();
  for (int64_t r = 0; r < n; ++r) {
    const int64_t g = row0 + r;
    const bool first = b.first_step && b.first_step[g];
    if (c.has_memory_token() && !first) {
      ws.rows_a.push_back(int32_t(r));
      ws.set_a.push_back(b.group ? b.group[g] : int32_t(g));
    } else {
      ws.rows_b.push_back(int32_t(r));
    }
  }
  if (c.uses_shared_memory())
    for (int32_t s : ws.set_a)
      SRMT_CHECK(s >= 0 && s < b.num_groups, "row's shared-memory set {} out of range [0, {})", s,
                 b.num_groups);
  ws.n = n;
  ws.dropout = drop;
  Plan(ws.act_buf, ws.a, c, n, int64_t(ws.rows_a.size()), int64_t(ws.rows_b.size()), N, drop);
  Acts<T>& a = ws.a;

  // Encoder.
  nn::nchw_to_nhwc(a.x0, b.obs + row0 * C0 * mm, n, C0, m, m);
  nn::conv3x3_forward(a.c[0], a.x0, P(conv0_w), P(conv0_b), n, m, m, C0, F);
  for (int i = 0; i < c.num_res_blocks; ++i) {
    nn::relu_forward(a.r1[i], a.c[i], n * mm * F);
    nn::conv3x3_forward(a.r2[i], a.r1[i], P(rb1_w[i]), P(rb1_b[i]), n, m, m, F, F);
    nn::relu_forward(a.r2[i], a.r2[i], n * mm * F);
    nn::conv3x3_forward(a.c[i + 1], a.r2[i], P(rb2_w[i]), P(rb2_b[i]), n, m, m, F, F);
    MapMat<T>(a.c[i + 1], n, mm * F) += CMapMat<T>(a.c[i], n, mm * F);
  }
  nn::relu_forward(a.f, a.c[c.num_res_blocks], n * mm * F);
  nn::nhwc_to_nchw(a.flat, a.f, n, F, m, m);
  nn::linear_forward(a.enc, a.flat, P(lin_w), P(lin_b), n, F * mm, H);
  nn::relu_forward(a.enc, a.enc, n * H);
  if (out.encoding) std::copy_n(a.enc, n * H, out.encoding + row0 * H);

  // Core.
  if (c.transformer()) {
    for (int gi = 0; gi < 2; ++gi) {
      Group<T>& g = gi == 0 ? a.ga : a.gb;
      const std::vector<int32_t>& rows = gi == 0 ? ws.rows_a : ws.rows_b;
      const int64_t R = g.rows, Tk = g.T_, S = g.S;
      if (R == 0) continue;
      const bool mem = gi == 0;
      const bool cross = mem && c.uses_shared_memory();
      // Tokens [memory?, history, current] plus position embeddings 0..Tk-1.
      for (int64_t i = 0; i < R; ++i) {
        const int64_t r = rows[i], gr = row0 + r;
        T* h = g.h0 + i * Tk * H;
        int64_t t = 0;
        if (mem) std::copy_n(b.memory + gr * H, H, h + (t++) * H);
        std::copy_n(b.history + gr * L * H, L * H, h + t * H);
        t += L;
        std::copy_n(a.enc + r * H, H, h + t * H);
        MapMat<T>(h, Tk, H) += CMapMat<T>(P(wpe), Tk, H);
      }
      nn::layernorm_forward(g.ln1, g.ln1_m, g.ln1_r, g.h0, P(ln1_w), P(ln1_b), R * Tk, H,
                            c.layer_norm_eps);
      // Kept tokens: memory token (if any) and the last.
      std::vector<int32_t> sel =
          mem ? std::vector<int32_t>{0, int32_t(Tk - 1)} : std::vector<int32_t>{int32_t(Tk - 1)};
      for (int64_t i = 0; i < R; ++i)
        for (int64_t s = 0; s < S; ++s) {
          std::copy_n(g.ln1 + (i * Tk + sel[s]) * H, H, g.lnsel + (i * S + s) * H);
          std::copy_n(g.h0 + (i * Tk + sel[s]) * H, H, g.h1 + (i * S + s) * H);
        }
      CMapMat<T> wc(P(cattn_w), H, 3 * H);
      MapMat<T> q(g.q, R * S, H);
      q.noalias() = CMapMat<T>(g.lnsel, R * S, H) * wc.leftCols(H);
      q.rowwise() += CMapRow<T>(P(cattn_b), H);
      MapMat<T> kv(g.kv, R * Tk, 2 * H);
      kv.noalias() = CMapMat<T>(g.ln1, R * Tk, H) * wc.rightCols(2 * H);
      kv.rowwise() += CMapRow<T>(P(cattn_b) + H, 2 * H);
      nn::AttentionShape as{R, S, Tk, H, NH, H, S * H, 2 * H, Tk * 2 * H};
      nn::attention_forward(g.a, g.att, g.attm, g.q, g.kv, g.kv + H, nullptr, sel.data(), as, p,
                            rng);
      nn::conv1d_forward(g.ap, g.a, P(cproj_w), P(cproj_b), R * S, H, H);
      if (drop) nn::dropout_forward(g.ap, g.apm, g.ap, R * S * H, p, *rng);
      MapMat<T>(g.h1, R * S, H) += CMapMat<T>(g.ap, R * S, H);
      if (cross) {
        std::copy_n(g.h1, R * S * H, g.h2);
        nn::layernorm_forward(g.lnc, g.lnc_m, g.lnc_r, g.h1, P(lnx_w), P(lnx_b), R * S, H,
                              c.layer_norm_eps);
        nn::conv1d_forward(g.qc, g.lnc, P(xq_w), P(xq_b), R * S, H, H);
        nn::AttentionShape xs{R, S, N, H, NH, H, S * H, 2 * H, N * 2 * H};
        nn::attention_forward(g.ca, g.catt, g.cattm, g.qc, Aligned64(kvc_), Aligned64(kvc_) + H,
                              ws.set_a.data(), static_cast<const int32_t*>(nullptr), xs, p, rng);
        nn::conv1d_forward(g.cp, g.ca, P(xproj_w), P(xproj_b), R * S, H, H);
        if (drop) nn::dropout_forward(g.cp, g.cpm, g.cp, R * S * H, p, *rng);
        MapMat<T>(g.h2, R * S, H) += CMapMat<T>(g.cp, R * S, H);
      }
      nn::layernorm_forward(g.ln2, g.ln2_m, g.ln2_r, g.h2, P(ln2_w), P(ln2_b), R * S, H,
                            c.layer_norm_eps);
      nn::conv1d_forward(g.fc, g.ln2, P(fc_w), P(fc_b), R * S, H, 4 * H);
      nn::gelu_forward(g.gl, g.fc, R * S * 4 * H);
      nn::conv1d_forward(g.mo, g.gl, P(mproj_w), P(mproj_b), R * S, 4 * H, H);
      if (drop) nn::dropout_forward(g.mo, g.mom, g.mo, R * S * H, p, *rng);
      MapMat<T>(g.h3, R * S, H) = CMapMat<T>(g.h2, R * S, H) + CMapMat<T>(g.mo, R * S, H);
      nn::layernorm_forward(g.y, g.y_m, g.y_r, g.h3, P(lnf_w), P(lnf_b), R * S, H,
                            c.layer_norm_eps);
      for (int64_t i = 0; i < R; ++i) {
        std::copy_n(g.y + (i * S + S - 1) * H, H, a.core_out + rows[i] * H);
        std::copy_n(g.y + (i * S) * H, H, a.memtok + rows[i] * H);
      }
    }
    if (out.new_memory) {
      if (c.has_memory_token())
        nn::linear_forward(out.new_memory + row0 * H, a.memtok, P(mem_head_w),
                           static_cast<const T*>(nullptr), n, H, H);
      else
        std::fill_n(out.new_memory + row0 * H, n * H, T(0));
    }
  } else if (c.core == CoreKind::kGru) {
    for (int64_t r = 0; r < n; ++r) {
      const int64_t gr = row0 + r;
      const bool first = b.first_step && b.first_step[gr];
      if (first)
        std::fill_n(a.hprev + r * H, H, T(0));
      else
        std::copy_n(b.memory + gr * H, H, a.hprev + r * H);
    }
    nn::gru_cell_forward(a.core_out, a.gi, a.gh, a.gr, a.gz, a.gn, a.enc, a.hprev, P(gru_wih),
                         P(gru_bih), P(gru_whh), P(gru_bhh), n, H);
    if (out.new_memory) std::copy_n(a.core_out, n * H, out.new_memory + row0 * H);
  } else {  // empty core
    std::copy_n(a.enc, n * H, a.core_out);
    if (out.new_memory) std::fill_n(out.new_memory + row0 * H, n * H, T(0));
  }

  // Heads.
  nn::linear_forward(a.logits, a.core_out, P(dist_w), P(dist_b), n, H, A);
  nn::linear_forward(a.value, a.core_out, P(critic_w), P(critic_b), n, H, 1);
  if (out.logits) std::copy_n(a.logits, n * A, out.logits + row0 * A);
  if (out.value) std::copy_n(a.value, n, out.value + row0);
}

template <typename T>
void SrmtModel<T>::ChunkBackward(const StepBatch<T>& b, int64_t row0, int64_t n,
                                 const StepCotangents<T>& cot, Workspace<T>& ws,
                                 const InputGrads<T>& ig) {
  const ModelConfig& c = cfg_;
  const int64_t C0 = c.obs_channels, m = c.obs_size, F = c.num_filters, H = c.hidden_size;
  const int64_t L = c.history_len, A = c.num_actions, NH = c.num_heads, mm = m * m;
  const int64_t N = b.shared_size;
  (void)C0;
  SRMT_CHECK_EQ(ws.n, n);
  Acts<T>& a = ws.a;
  Plan(ws.dact_buf, ws.d, c, n, int64_t(ws.rows_a.size()), int64_t(ws.rows_b.size()), N,
       ws.dropout);
  std::fill(ws.dact_buf.begin(), ws.dact_buf.end(), T(0));
  Acts<T>& d = ws.d;

  // Heads.
  if (cot.d_logits)
    nn::linear_backward(d.core_out, G(dist_w), G(dist_b), cot.d_logits + row0 * A, a.core_out,
                        P(dist_w), n, H, A);
  if (cot.d_value)
    nn::linear_backward(d.core_out, G(critic_w), G(critic_b), cot.d_value + row0, a.core_out,
                        P(critic_w), n, H, 1);

  if (c.transformer()) {
    if (cot.d_new_memory && c.has_memory_token())
      nn::linear_backward(d.memtok, G(mem_head_w), static_cast<T*>(nullptr),
                          cot.d_new_memory + row0 * H, a.memtok, P(mem_head_w), n, H, H);
    for (int gi = 0; gi < 2; ++gi) {
      Group<T>& g = gi == 0 ? a.ga : a.gb;
      Group<T>& dg = gi == 0 ? d.ga : d.gb;
      const std::vector<int32_t>& rows = gi == 0 ? ws.rows_a : ws.rows_b;
      const int64_t R = g.rows, Tk = g.T_, S = g.S;
      if (R == 0) continue;
      const bool mem = gi == 0;
      const bool cross = mem && c.uses_shared_memory();
      std::vector<int32_t> sel =
          mem ? std::vector<int32_t>{0, int32_t(Tk - 1)} : std::vector<int32_t>{int32_t(Tk - 1)};
      for (int64_t i = 0; i < R; ++i) {
        MapRow<T>(dg.y + (i * S + S - 1) * H, H) += CMapRow<T>(d.core_out + rows[i] * H, H);
        MapRow<T>(dg.y + (i * S) * H, H) += CMapRow<T>(d.memtok + rows[i] * H, H);
      }
      nn::layernorm_backward(dg.h3, G(lnf_w), G(lnf_b), dg.y, g.h3, P(lnf_w), g.y_m, g.y_r, R * S,
                             H);
      // h3 = h2 + dropout(mo)
      MapMat<T>(dg.h2, R * S, H) += CMapMat<T>(dg.h3, R * S, H);
      if (g.mom)
        nn::dropout_backward(dg.mo, dg.h3, g.mom, R * S * H);
      else
        std::copy_n(dg.h3, R * S * H, dg.mo);
      nn::conv1d_backward(dg.gl, G(mproj_w), G(mproj_b), dg.mo, g.gl, P(mproj_w), R * S, 4 * H, H);
      nn::gelu_backward(dg.fc, dg.gl, g.fc, R * S * 4 * H);
      nn::conv1d_backward(dg.ln2, G(fc_w), G(fc_b), dg.fc, g.ln2, P(fc_w), R * S, H, 4 * H);
      nn::layernorm_backward(dg.h2, G(ln2_w), G(ln2_b), dg.ln2, g.h2, P(ln2_w), g.ln2_m, g.ln2_r,
                             R * S, H);
      if (cross) {
        // h2 = h1 + dropout(cp); cp = c_proj(ca); ca = attn(qc, kvc); qc = q_attn(ln_c(h1))
        MapMat<T>(dg.h1, R * S, H) += CMapMat<T>(dg.h2, R * S, H);
        if (g.cpm)
          nn::dropout_backward(dg.cp, dg.h2, g.cpm, R * S * H);
        else
          std::copy_n(dg.h2, R * S * H, dg.cp);
        nn::conv1d_backward(dg.ca, G(xproj_w), G(xproj_b), dg.cp, g.ca, P(xproj_w), R * S, H, H);
        nn::AttentionShape xs{R, S, N, H, NH, H, S * H, 2 * H, N * 2 * H};
        nn::attention_backward(dg.qc, Aligned64(ws.dkvc), Aligned64(ws.dkvc) + H, dg.ca, g.catt,
                               g.cattm, g.qc, Aligned64(kvc_), Aligned64(kvc_) + H, ws.set_a.data(),
                               static_cast<const int32_t*>(nullptr), xs);
        nn::conv1d_backward(dg.lnc, G(xq_w), G(xq_b), dg.qc, g.lnc, P(xq_w), R * S, H, H);
        nn::layernorm_backward(dg.h1, G(lnx_w), G(lnx_b), dg.lnc, g.h1, P(lnx_w), g.lnc_m, g.lnc_r,
                               R * S, H);
      }
      // h1 = h0[sel] + dropout(ap); ap = c_proj(a)
      if (g.apm)
        nn::dropout_backward(dg.ap, dg.h1, g.apm, R * S * H);
      else
        std::copy_n(dg.h1, R * S * H, dg.ap);
      nn::conv1d_backward(dg.a, G(cproj_w), G(cproj_b), dg.ap, g.a, P(cproj_w), R * S, H, H);
      nn::AttentionShape as{R, S, Tk, H, NH, H, S * H, 2 * H, Tk * 2 * H};
      nn::attention_backward(dg.q, dg.kv, dg.kv + H, dg.a, g.att, g.attm, g.q, g.kv, g.kv + H,
                             static_cast<const int32_t*>(nullptr), sel.data(), as);
      CMapMat<T> wc(P(cattn_w), H, 3 * H);
      MapMat<T> dwc(G(cattn_w), H, 3 * H);
      CMapMat<T> dq(dg.q, R * S, H), dkv(dg.kv, R * Tk, 2 * H);
      dwc.leftCols(H).noalias() += CMapMat<T>(g.lnsel, R * S, H).transpose() * dq;
      dwc.rightCols(2 * H).noalias() += CMapMat<T>(g.ln1, R * Tk, H).transpose() * dkv;
      nn::add_column_sums(G(cattn_b), dg.q, R * S, H);
      nn::add_column_sums(G(cattn_b) + H, dg.kv, R * Tk, 2 * H);
      MapMat<T>(dg.lnsel, R * S, H).noalias() = dq * wc.leftCols(H).transpose();
      MapMat<T>(dg.ln1, R * Tk, H).noalias() = dkv * wc.rightCols(2 * H).transpose();
      for (int64_t i = 0; i < R; ++i)
        for (int64_t s = 0; s < S; ++s) {
          MapRow<T>(dg.ln1 + (i * Tk + sel[s]) * H, H) += CMapRow<T>(dg.lnsel + (i * S + s) * H, H);
          MapRow<T>(dg.h0 + (i * Tk + sel[s]) * H, H) += CMapRow<T>(dg.h1 + (i * S + s) * H, H);
        }
      nn::layernorm_backward(dg.h0, G(ln1_w), G(ln1_b), dg.ln1, g.h0, P(ln1_w), g.ln1_m, g.ln1_r,
                             R * Tk, H);
      // Tokens and position embeddings.
      T* dwpe = G(wpe);
      for (int64_t i = 0; i < R; ++i) {
        const int64_t r = rows[i], gr = row0 + r;
        const T* dh = dg.h0 + i * Tk * H;
        MapMat<T>(dwpe, Tk, H) += CMapMat<T>(dh, Tk, H);
        int64_t t = 0;
        if (mem) {
          if (ig.memory) MapRow<T>(ig.memory + gr * H, H) += CMapRow<T>(dh, H);
          ++t;
        }
        if (ig.history) MapMat<T>(ig.history + gr * L * H, L, H) += CMapMat<T>(dh + t * H, L, H);
        t += L;
        MapRow<T>(d.enc + r * H, H) += CMapRow<T>(dh + t * H, H);
      }
    }
  } else if (c.core == CoreKind::kGru) {
    if (cot.d_new_memory)
      MapMat<T>(d.core_out, n, H) += CMapMat<T>(cot.d_new_memory + row0 * H, n, H);
    nn::gru_cell_backward(d.enc, d.hprev, G(gru_wih), G(gru_bih), G(gru_whh), G(gru_bhh), d.gi,
                          d.gh, d.core_out, a.gh, a.gr, a.gz, a.gn, a.enc, a.hprev, P(gru_wih),
                          P(gru_whh), n, H);
    if (ig.memory)
      for (int64_t r = 0; r < n; ++r) {
        const int64_t gr = row0 + r;
        if (b.first_step && b.first_step[gr]) continue;
        MapRow<T>(ig.memory + gr * H, H) += CMapRow<T>(d.hprev + r * H, H);
      }
  } else {
    MapMat<T>(d.enc, n, H) += CMapMat<T>(d.core_out, n, H);
  }

  // Encoder: enc = relu(linear(flat)), flat = nchw(relu(c[k])),
  // c[i+1] = c[i] + conv2(relu(conv1(relu(c[i])))).
  std::vector<T>& tmp = ws.tmp;
  tmp.assign(std::max<int64_t>(n * H, n * mm * F), T(0));
  nn::relu_backward(tmp.data(), d.enc, a.enc, n * H);
  nn::linear_backward(d.flat, G(lin_w), G(lin_b), tmp.data(), a.flat, P(lin_w), n, F * mm, H);
  nn::nhwc_to_nchw_backward(d.f, d.flat, n, F, m, m);
  const int k = c.num_res_blocks;
  nn::relu_backward(d.c[k], d.f, a.f, n * mm * F);
  for (int i = k - 1; i >= 0; --i) {
    MapMat<T>(d.c[i], n, mm * F) += CMapMat<T>(d.c[i + 1], n, mm * F);
    nn::conv3x3_backward(d.r2[i], G(rb2_w[i]), G(rb2_b[i]), d.c[i + 1], a.r2[i], P(rb2_w[i]), n, m,
                         m, F, F);
    std::fill_n(tmp.data(), n * mm * F, T(0));
    nn::relu_backward(tmp.data(), d.r2[i], a.r2[i], n * mm * F);
    nn::conv3x3_backward(d.r1[i], G(rb1_w[i]), G(rb1_b[i]), tmp.data(), a.r1[i], P(rb1_w[i]), n, m,
                         m, F, F);
    nn::relu_backward(d.c[i], d.r1[i], a.r1[i], n * mm * F);
  }
  nn::conv3x3_backward(static_cast<T*>(nullptr), G(conv0_w), G(conv0_b), d.c[0], a.x0, P(conv0_w),
                       n, m, m, c.obs_channels, F);
}

template <typename T>
int64_t SrmtModel<T>::AutoChunkRows() const {
  // Chunks bound the activation memory (about 64 Mi values per buffer).
  const int64_t per_row = std::max<int64_t>(
      1, int64_t(cfg_.obs_size) * cfg_.obs_size * cfg_.num_filters * (3 * cfg_.num_res_blocks + 4) +
             int64_t(cfg_.hidden_size) * (cfg_.history_len + 2) * 12);
  return std::max<int64_t>(1, (int64_t(64) << 20) / per_row);
}

template <typename T>
void SrmtModel<T>::CheckBatch(const StepBatch<T>& b) const {
  SRMT_CHECK_GE(b.rows, 0);
  SRMT_CHECK(b.rows == 0 || b.obs != nullptr, "batch has no obs");
  if (cfg_.history_len > 0 && cfg_.transformer())
    SRMT_CHECK(b.rows == 0 || b.history != nullptr, "batch has no history");
  if (cfg_.has_memory_token() || cfg_.core == CoreKind::kGru)
    SRMT_CHECK(b.rows == 0 || b.memory != nullptr || b.first_step != nullptr,
               "batch has no memory");
  if (!cfg_.uses_shared_memory()) return;
  SRMT_CHECK(b.shared_memory != nullptr && b.shared_size > 0,
             "an SRMT batch needs a shared memory (shared_size {})", b.shared_size);
  if (b.group) {
    for (int64_t r = 0; r < b.rows; ++r)
      SRMT_CHECK(b.group[r] >= 0 && b.group[r] < b.num_groups,
                 "row {}: shared-memory set {} out of range [0, {})", r, b.group[r], b.num_groups);
  } else {
    SRMT_CHECK_GE(b.num_groups, b.rows);
  }
}

template <typename T>
int SrmtModel<T>::PrepareWorkers(int64_t rows) {
  const int workers = int(std::max<int64_t>(1, std::min<int64_t>(nn::NumThreads(), rows)));
  while (static_cast<int>(ws_.size()) < workers) ws_.push_back(std::make_unique<Workspace<T>>());
  // Parallelism is by rows only: Eigen's own parallel GEMM busy-waits, which costs whole time
  // slices on a busy machine.
  Eigen::setNbThreads(1);
  return workers;
}

// Worker w's rows: a contiguous share of [0, rows).
static std::pair<int64_t, int64_t> Share(int64_t rows, int w, int workers) {
  return {rows * w / workers, rows * (w + 1) / workers};
}

template <typename T>
void SrmtModel<T>::Infer(const StepBatch<T>& b, const StepOutputs<T>& out, int shares) {
  CheckBatch(b);
  if (cfg_.uses_shared_memory()) SharedKvForward(b);
  const int workers = PrepareWorkers(b.rows);
  const int parts =
      shares > 0 ? int(std::max<int64_t>(1, std::min<int64_t>(shares, b.rows))) : workers;
  const int64_t chunk = AutoChunkRows();
  // Share s runs on thread s % workers (static schedule, chunk 1), in that thread's workspace.
#pragma omp parallel for num_threads(std::min(workers, parts)) schedule(static, 1)
  for (int s = 0; s < parts; ++s) {
    const auto [lo, hi] = Share(b.rows, s, parts);
    Workspace<T>& ws = *ws_[size_t(s % std::min(workers, parts))];
    for (int64_t r0 = lo; r0 < hi; r0 += chunk)
      ChunkForward(b, r0, std::min(chunk, hi - r0), out, ws, false, nullptr);
  }
}

template <typename T>
void SrmtModel<T>::Forward(const StepBatch<T>& b, const StepOutputs<T>& out, bool dropout,
                           std::mt19937_64* rng) {
  CheckBatch(b);
  if (cfg_.uses_shared_memory()) SharedKvForward(b);
  const int workers = PrepareWorkers(b.rows);
  forward_workers_ = workers;
  for (int w = 0; w < workers; ++w)
    if (rng) ws_[w]->rng.seed((*rng)());
#pragma omp parallel for num_threads(workers) schedule(static, 1)
  for (int w = 0; w < workers; ++w) {
    const auto [lo, hi] = Share(b.rows, w, workers);
    ChunkForward(b, lo, hi - lo, out, *ws_[w], dropout, &ws_[w]->rng);
  }
}

template <typename T>
void SrmtModel<T>::ReduceGrads(int workers) {
  const int64_t n = trainable_prefix();
  for (int w = 0; w < workers; ++w)
    nn::MapVec<T>(grads_.data(), n) += nn::CMapVec<T>(ws_[w]->grads, n);
}

template <typename T>
void SrmtModel<T>::StartBackward(const StepBatch<T>& b, int workers) {
  const int64_t kv = b.num_groups * b.shared_size * 2 * cfg_.hidden_size;
  for (int w = 0; w < workers; ++w) {
    Workspace<T>& ws = *ws_[w];
    if (cfg_.uses_shared_memory()) ws.dkvc.assign(kv + kAlignPad<T>, T(0));
    // Every worker, the first too, adds into a zeroed buffer of its own from a 64-byte aligned
    // start (see Aligned64; grads_ is a plain vector at whatever address the allocator chose),
    // and ReduceGrads adds them into grads_ in worker order.
    ws.own_grads.assign(grads_.size() + kAlignPad<T>, T(0));
    ws.grads = Aligned64(ws.own_grads);
  }
}

template <typename T>
void SrmtModel<T>::Backward(const StepBatch<T>& b, const StepCotangents<T>& cot,
                            const InputGrads<T>& ig) {
  const int workers = forward_workers_;
  SRMT_CHECK(workers > 0, "Backward without a preceding Forward");
  StartBackward(b, workers);
#pragma omp parallel for num_threads(workers) schedule(static, 1)
  for (int w = 0; w < workers; ++w) {
    const auto [lo, hi] = Share(b.rows, w, workers);
    ChunkBackward(b, lo, hi - lo, cot, *ws_[w], ig);
  }
  ReduceGrads(workers);
  if (cfg_.uses_shared_memory()) SharedKvBackward(b, workers, ig);
  forward_workers_ = 0;
}

template <typename T>
void SrmtModel<T>::TrainStep(const StepBatch<T>& b, const ChunkLoss& loss, bool dropout,
                             std::mt19937_64* rng, int64_t chunk_rows,
                             const WorkerSlice<T>* slice) {
  CheckBatch(b);
  if (cfg_.uses_shared_memory()) SharedKvForward(b);
  const int64_t A = cfg_.num_actions;
  if (chunk_rows <= 0) chunk_rows = AutoChunkRows();
  const int threads = PrepareWorkers(b.rows);
  // This process's workers [first, first + count) of `total`; without a slice, all of them.
  const int total = slice ? slice->total : threads;
  const int first = slice ? slice->first : 0;
  const int count = slice ? slice->count : threads;
  if (slice) {
    SRMT_CHECK(first >= 0 && count >= 1 && first + count <= total && total <= b.rows,
               "worker slice [{}, {}) of {} for {} rows", first, first + count, total, b.rows);
    while (static_cast<int>(ws_.size()) < count) ws_.push_back(std::make_unique<Workspace<T>>());
  }
  // Every process draws every worker's dropout seed, in worker order, and keeps its own.
  for (int w = 0; w < total; ++w) {
    if (!rng) break;
    const uint64_t seed = (*rng)();
    if (w >= first && w < first + count) ws_[size_t(w - first)]->rng.seed(seed);
  }
  StartBackward(b, count);
  std::vector<T> dl(b.rows * A, T(0)), dv(b.rows, T(0));
#pragma omp parallel for num_threads(std::min(count, threads)) schedule(static, 1)
  for (int w = 0; w < count; ++w) {
    const auto [lo, hi] = Share(b.rows, first + w, total);
    Workspace<T>& ws = *ws_[size_t(w)];
    for (int64_t r0 = lo; r0 < hi; r0 += chunk_rows) {
      const int64_t n = std::min(chunk_rows, hi - r0);
      ChunkForward(b, r0, n, StepOutputs<T>{}, ws, dropout, &ws.rng);
      loss(r0, n, ws.a.logits, ws.a.value, dl.data() + r0 * A, dv.data() + r0);
      StepCotangents<T> cot{dl.data(), dv.data(), nullptr};
      ChunkBackward(b, r0, n, cot, ws, InputGrads<T>{});
    }
  }
  if (!slice) {
    ReduceGrads(count);
    if (cfg_.uses_shared_memory()) SharedKvBackward(b, count, InputGrads<T>{});
    return;
  }
  // As ReduceGrads and SharedKvBackward add the workers' sums, continuing the previous
  // processes' sums.
  const int64_t n = trainable_prefix();
  const int64_t nkv =
      cfg_.uses_shared_memory() ? b.num_groups * b.shared_size * 2 * cfg_.hidden_size : 0;
  std::vector<T> dkvc(size_t(nkv) + kAlignPad<T>);
  T* kv = Aligned64(dkvc);
  typename WorkerSlice<T>::Buffers sums{{grads_.data(), n}};
  if (nkv > 0) sums.emplace_back(kv, nkv);
  slice->ordered_sum(sums, [&](bool prefixed) {
    for (int w = 0; w < count; ++w)
      nn::MapVec<T>(grads_.data(), n) += nn::CMapVec<T>(ws_[size_t(w)]->grads, n);
    if (nkv == 0) return;
    for (int w = 0; w < count; ++w) {
      const T* own = Aligned64(ws_[size_t(w)]->dkvc);
      if (w == 0 && !prefixed)
        std::copy_n(own, nkv, kv);
      else
        nn::MapVec<T>(kv, nkv) += nn::CMapVec<T>(own, nkv);
    }
  });
  if (nkv > 0) SharedKvParamBackward(b, kv, InputGrads<T>{});
}

template <typename T>
double SrmtModel<T>::InferMacsPerRow(int64_t shared_size, double rows_per_group) const {
  const double m2 = double(cfg_.obs_size) * cfg_.obs_size, F = cfg_.num_filters,
               H = cfg_.hidden_size, L = cfg_.history_len, C0 = cfg_.obs_channels;
  double macs = m2 * 9 * C0 * F + cfg_.num_res_blocks * 2 * m2 * 9 * F * F + F * m2 * H;
  if (cfg_.transformer()) {
    const double Tk = cfg_.has_memory_token() ? L + 2 : L + 1;
    const double S = cfg_.has_memory_token() ? 2 : 1;
    macs += Tk * H * 2 * H + S * H * H + S * Tk * H * 2 + S * H * H + S * 8 * H * H;
    if (cfg_.uses_shared_memory())
      macs += 2 * S * H * H + S * shared_size * H * 2 +
              shared_size * H * 2 * H / std::max(1.0, rows_per_group);
    if (cfg_.has_memory_token()) macs += H * H;
  } else if (cfg_.core == CoreKind::kGru) {
    macs += 6 * H * H;
  }
  return macs + H * (cfg_.num_actions + 1);
}

#undef P
#undef G

template class SrmtModel<float>;
template class SrmtModel<double>;

}  // namespace srmt::model
