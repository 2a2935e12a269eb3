// SrmtModel: parameter layout (reference state_dict names), initialisation, forward, backward.
//
// Exactness-preserving shortcuts (both give the reference outputs bit-for-bit in exact
// arithmetic): the shared memory's cross-attention keys/values are computed once per set
// (environment), not once per agent; and since the single block's only used outputs are the
// memory token and the last token, everything past the self-attention keys/values runs for
// those tokens only.
#include "common/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "common/model/parts.hpp"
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

using parts::Aligned64;
using parts::Arena;
using parts::kAlignPad;

// A chunk's activations (and, in a second one, their cotangents): the parts' own.
template <typename T>
struct Acts {
  parts::EncoderActs<T> enc;
  parts::TransformerGroup<T> ga, gb;  // rows with a memory token, rows without
  T *core_out, *memtok;
  parts::GruActs<T> gru;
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

// The inputs of a chunk's row group gi: group a (gi 0) holds the rows with a memory token and,
// where the core uses it, cross-attention to the shared memory (keys and values `kvc`); group
// b (gi 1) the rows without.
template <typename T>
parts::GroupInputs<T> GroupInputsOf(int gi, const StepBatch<T>& b, int64_t row0,
                                    const Workspace<T>& ws, const ModelConfig& c, const T* kvc) {
  return {&b,
          row0,
          gi == 0 ? &ws.rows_a : &ws.rows_b,
          gi == 0,
          gi == 0 && c.uses_shared_memory(),
          kvc,
          ws.set_a.data()};
}

// Where each part's parameters live in the contiguous buffer.
struct Offsets {
  parts::EncoderParams enc;
  parts::TransformerParams tf;  // transformer cores
  parts::GruParams gru;         // the GRU core
  parts::HeadParams heads;
};

namespace {

// The reference state_dict's order: encoder, core, heads, then core.wpe.
Offsets ComputeOffsets(const ModelConfig& c, nn::ParamLayout& l) {
  Offsets o{};
  o.enc = parts::AddEncoder(l, c);
  if (c.transformer())
    o.tf = parts::AddTransformer(l, c);
  else if (c.core == CoreKind::kGru)
    o.gru = parts::AddGru(l, c);
  o.heads = parts::AddHeads(l, c);
  if (c.transformer()) parts::AddPositionEmbeddings(l, c, o.tf);
  return o;
}

template <typename T>
void PlanActs(Arena<T>& ar, Acts<T>& a, const ModelConfig& c, int64_t n, int64_t na, int64_t nb,
              int64_t N, bool dropout) {
  const int64_t H = c.hidden_size, L = c.history_len;
  parts::PlanEncoder(ar, a.enc, c, n);
  if (c.transformer()) {
    parts::PlanTransformerGroup(ar, a.ga, c, na, L + 2, 2, c.uses_shared_memory(), N, dropout);
    parts::PlanTransformerGroup(ar, a.gb, c, nb, L + 1, 1, false, N, dropout);
  }
  a.core_out = ar.Take(n * H);
  a.memtok = ar.Take(n * H);
  if (c.core == CoreKind::kGru) parts::PlanGru(ar, a.gru, c, n);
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

template <typename T>
void SrmtModel<T>::SharedKvForward(const StepBatch<T>& b) {
  const int64_t H = cfg_.hidden_size, GN = b.num_groups * b.shared_size;
  kvc_.resize(GN * 2 * H + kAlignPad<T>);
  nn::conv1d_forward(Aligned64(kvc_), b.shared_memory, params_.data() + off_->tf.xc_attn_w,
                     params_.data() + off_->tf.xc_attn_b, GN, H, 2 * H);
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
  const parts::TransformerParams& o = off_->tf;
  nn::conv1d_backward(ig.shared_memory, g + o.xc_attn_w, g + o.xc_attn_b, dkvc, b.shared_memory,
                      params_.data() + o.xc_attn_w, GN, H, 2 * H);
  const int64_t nw = int64_t(H) * 2 * H, nb = 2 * H;
  nn::MapVec<T>(grads_.data() + o.xc_attn_w, nw) += nn::CMapVec<T>(g + o.xc_attn_w, nw);
  nn::MapVec<T>(grads_.data() + o.xc_attn_b, nb) += nn::CMapVec<T>(g + o.xc_attn_b, nb);
}

template <typename T>
void SrmtModel<T>::ChunkForward(const StepBatch<T>& b, int64_t row0, int64_t n,
                                const StepOutputs<T>& out, Workspace<T>& ws, bool dropout,
                                std::mt19937_64* rng) {
  const ModelConfig& c = cfg_;
  const int64_t C0 = c.obs_channels, m = c.obs_size, H = c.hidden_size, A = c.num_actions;
  const int64_t mm = m * m, N = b.shared_size;
  const double pdrop = dropout ? c.dropout : 0.0;
  const bool drop = pdrop > 0;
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
  const T* p = params_.data();
  const Offsets& o = *off_;

  parts::encoder_forward(a.enc, b.obs + row0 * C0 * mm, p, o.enc, c, n);
  if (out.encoding) std::copy_n(a.enc.enc, n * H, out.encoding + row0 * H);

  if (c.transformer()) {
    for (int gi = 0; gi < 2; ++gi) {
      parts::TransformerGroup<T>& g = gi == 0 ? a.ga : a.gb;
      if (g.rows == 0) continue;
      const parts::GroupInputs<T> in = GroupInputsOf(gi, b, row0, ws, c, Aligned64(kvc_));
      parts::transformer_group_forward(g, a.core_out, a.memtok, a.enc.enc, in, p, o.tf, c, pdrop,
                                       rng);
    }
    if (out.new_memory) {
      if (c.has_memory_token())
        parts::memory_head_forward(out.new_memory + row0 * H, a.memtok, p, o.tf, n, H);
      else
        std::fill_n(out.new_memory + row0 * H, n * H, T(0));
    }
  } else if (c.core == CoreKind::kGru) {
    parts::gru_core_forward(a.gru, a.core_out, a.enc.enc, b, row0, n, p, o.gru, H);
    if (out.new_memory) std::copy_n(a.core_out, n * H, out.new_memory + row0 * H);
  } else {  // empty core
    std::copy_n(a.enc.enc, n * H, a.core_out);
    if (out.new_memory) std::fill_n(out.new_memory + row0 * H, n * H, T(0));
  }

  parts::heads_forward(a.logits, a.value, a.core_out, p, o.heads, n, H, A);
  if (out.logits) std::copy_n(a.logits, n * A, out.logits + row0 * A);
  if (out.value) std::copy_n(a.value, n, out.value + row0);
}

template <typename T>
void SrmtModel<T>::ChunkBackward(const StepBatch<T>& b, int64_t row0, int64_t n,
                                 const StepCotangents<T>& cot, Workspace<T>& ws,
                                 const InputGrads<T>& ig) {
  const ModelConfig& c = cfg_;
  const int64_t H = c.hidden_size, A = c.num_actions, N = b.shared_size;
  SRMT_CHECK_EQ(ws.n, n);
  Acts<T>& a = ws.a;
  Plan(ws.dact_buf, ws.d, c, n, int64_t(ws.rows_a.size()), int64_t(ws.rows_b.size()), N,
       ws.dropout);
  std::fill(ws.dact_buf.begin(), ws.dact_buf.end(), T(0));
  Acts<T>& d = ws.d;
  const T* p = params_.data();
  T* g = ws.grads;
  const Offsets& o = *off_;

  parts::heads_backward(d.core_out, g, cot.d_logits ? cot.d_logits + row0 * A : nullptr,
                        cot.d_value ? cot.d_value + row0 : nullptr, a.core_out, p, o.heads, n, H,
                        A);
  if (c.transformer()) {
    if (cot.d_new_memory && c.has_memory_token())
      parts::memory_head_backward(d.memtok, g, cot.d_new_memory + row0 * H, a.memtok, p, o.tf, n,
                                  H);
    for (int gi = 0; gi < 2; ++gi) {
      parts::TransformerGroup<T>& ag = gi == 0 ? a.ga : a.gb;
      parts::TransformerGroup<T>& dg = gi == 0 ? d.ga : d.gb;
      if (ag.rows == 0) continue;
      const parts::GroupInputs<T> in = GroupInputsOf(gi, b, row0, ws, c, Aligned64(kvc_));
      parts::transformer_group_backward(dg, d.enc.enc, in.cross ? Aligned64(ws.dkvc) : nullptr,
                                        d.core_out, d.memtok, ag, in, g, p, o.tf, c, ig);
    }
  } else if (c.core == CoreKind::kGru) {
    if (cot.d_new_memory)
      MapMat<T>(d.core_out, n, H) += CMapMat<T>(cot.d_new_memory + row0 * H, n, H);
    parts::gru_core_backward(d.gru, d.enc.enc, d.core_out, a.gru, a.enc.enc, b, row0, n, g, p,
                             o.gru, H, ig);
  } else {
    MapMat<T>(d.enc.enc, n, H) += CMapMat<T>(d.core_out, n, H);
  }
  parts::encoder_backward(d.enc, g, a.enc, p, o.enc, c, n, ws.tmp);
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

template class SrmtModel<float>;
template class SrmtModel<double>;

}  // namespace srmt::model
