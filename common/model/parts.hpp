// The SRMT model's parts, each a forward/backward pair over one chunk of rows in the style of
// common/nn/layers.hpp: the ResNet encoder, the transformer core (one row group at a time:
// the rows with a memory token, or those without), the GRU core and the heads. Each part puts
// its parameters into the layout (Add*, in the reference state_dict's order) and keeps their
// offsets; it plans its activations in a workspace (Plan*). Forward reads the parameters at
// `p`; backward ADDS parameter gradients at `g` (the same offsets) and input cotangents where
// asked. SrmtModel (model.cpp) composes them and keeps the layout, the workers and the
// chunking; the AllCores conformance suite (tests/model) is the oracle for every part.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "common/nn/params.hpp"
#include "common/model/config.hpp"
#include "common/model/model.hpp"

namespace srmt::model::parts {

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

// Hands out consecutive slices of one buffer; a measuring pass (buf == nullptr) sizes it.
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

// ---- Encoder: enc = relu(linear(nchw(relu(c[k])))), c[0] = conv(obs),
// c[i+1] = c[i] + conv2(relu(conv1(relu(c[i])))) (the reference ResnetEncoder).
struct EncoderParams {
  int64_t conv0_w = 0, conv0_b = 0;
  std::vector<int64_t> rb1_w, rb1_b, rb2_w, rb2_b;
  int64_t lin_w = 0, lin_b = 0;
};
EncoderParams AddEncoder(nn::ParamLayout& layout, const ModelConfig& c);

template <typename T>
struct EncoderActs {
  T* x0 = nullptr;  // (n, m, m, C) the observation, NHWC
  std::vector<T*> c, r1, r2;
  T *f = nullptr, *flat = nullptr, *enc = nullptr;  // enc: (n, H)
};
template <typename T>
void PlanEncoder(Arena<T>& ar, EncoderActs<T>& a, const ModelConfig& c, int64_t n);

// obs: (n, C, m, m). The output is a.enc.
template <typename T>
void encoder_forward(EncoderActs<T>& a, const T* obs, const T* p, const EncoderParams& o,
                     const ModelConfig& c, int64_t n);
// From d.enc (the output's cotangent); d's other buffers are zeroed scratch, `tmp` scratch.
template <typename T>
void encoder_backward(EncoderActs<T>& d, T* g, const EncoderActs<T>& a, const T* p,
                      const EncoderParams& o, const ModelConfig& c, int64_t n, std::vector<T>& tmp);

// ---- Transformer core: one GPT-2 block over [memory?, history, current] tokens with position
// embeddings, cross-attention to the shared memory (SRMT), ln_f; only the memory token and the
// last token are kept past the self-attention keys/values. mem_head projects the memory
// token to the new memory.
struct TransformerParams {
  int64_t ln1_w = 0, ln1_b = 0, cattn_w = 0, cattn_b = 0, cproj_w = 0, cproj_b = 0;
  int64_t ln2_w = 0, ln2_b = 0;
  int64_t xc_attn_w = 0, xc_attn_b = 0, xq_w = 0, xq_b = 0, xproj_w = 0, xproj_b = 0;
  int64_t lnx_w = 0, lnx_b = 0;
  int64_t fc_w = 0, fc_b = 0, mproj_w = 0, mproj_b = 0;
  int64_t placeholder_w = 0, mem_head_w = 0, lnf_w = 0, lnf_b = 0;
  int64_t wpe = 0;  // last in the layout (AddPositionEmbeddings)
};
// Every parameter but the position embeddings.
TransformerParams AddTransformer(nn::ParamLayout& layout, const ModelConfig& c);
// core.wpe, last in the layout so that Adam can stop before its never-used rows.
void AddPositionEmbeddings(nn::ParamLayout& layout, const ModelConfig& c, TransformerParams& o);

// Activations of one row group (all rows with, or all without, a memory token).
template <typename T>
struct TransformerGroup {
  int64_t rows = 0, T_ = 0, S = 0;  // rows, tokens, kept tokens
  T *h0, *ln1, *ln1_m, *ln1_r, *lnsel, *q, *kv, *att, *attm, *a, *ap, *apm, *h1;
  T *lnc, *lnc_m, *lnc_r, *qc, *catt, *cattm, *ca, *cp, *cpm, *h2;
  T *ln2, *ln2_m, *ln2_r, *fc, *gl, *mo, *mom, *h3, *y, *y_m, *y_r;
};
// Tk tokens, S kept; `cross`: with cross-attention over N shared-memory vectors.
template <typename T>
void PlanTransformerGroup(Arena<T>& ar, TransformerGroup<T>& g, const ModelConfig& c, int64_t rows,
                          int64_t Tk, int64_t S, bool cross, int64_t N, bool dropout);

// Which rows of a chunk a group holds and what they attend to.
template <typename T>
struct GroupInputs {
  const StepBatch<T>* batch = nullptr;
  int64_t row0 = 0;                            // the chunk's first row in the batch
  const std::vector<int32_t>* rows = nullptr;  // the group's rows, within the chunk
  bool mem = false;                            // with a memory token
  bool cross = false;                          // with cross-attention
  const T* kvc = nullptr;                      // (sets, N, 2H) the shared memory's keys, values
  const int32_t* sets = nullptr;               // each row's shared-memory set
};

// enc: (chunk rows, H); writes each row's last token into core_out and its first (the memory
// token, where there is one) into memtok, at the row's chunk index. `drop` > 0: dropout.
template <typename T>
void transformer_group_forward(TransformerGroup<T>& g, T* core_out, T* memtok, const T* enc,
                               const GroupInputs<T>& in, const T* p, const TransformerParams& o,
                               const ModelConfig& c, double drop, std::mt19937_64* rng);
// From d_core_out and d_memtok (chunk rows, H): adds into d_enc, dkvc (cross-attention) and
// ig's memory and history; dg is zeroed scratch.
template <typename T>
void transformer_group_backward(TransformerGroup<T>& dg, T* d_enc, T* dkvc, const T* d_core_out,
                                const T* d_memtok, const TransformerGroup<T>& g,
                                const GroupInputs<T>& in, T* grads, const T* p,
                                const TransformerParams& o, const ModelConfig& c,
                                const InputGrads<T>& ig);

// new_memory (n, H) = mem_head(memtok); backward adds into d_memtok.
template <typename T>
void memory_head_forward(T* new_memory, const T* memtok, const T* p, const TransformerParams& o,
                         int64_t n, int64_t H);
template <typename T>
void memory_head_backward(T* d_memtok, T* g, const T* d_new_memory, const T* memtok, const T* p,
                          const TransformerParams& o, int64_t n, int64_t H);

// ---- GRU core: one torch.nn.GRU step from the row's memory (zero on a first step).
struct GruParams {
  int64_t wih = 0, whh = 0, bih = 0, bhh = 0;
};
GruParams AddGru(nn::ParamLayout& layout, const ModelConfig& c);

template <typename T>
struct GruActs {
  T *gi = nullptr, *gh = nullptr, *gr = nullptr, *gz = nullptr, *gn = nullptr, *hprev = nullptr;
};
template <typename T>
void PlanGru(Arena<T>& ar, GruActs<T>& a, const ModelConfig& c, int64_t n);

// core_out (n, H) = GRU(enc, memory); rows row0.. of the batch.
template <typename T>
void gru_core_forward(GruActs<T>& a, T* core_out, const T* enc, const StepBatch<T>& b, int64_t row0,
                      int64_t n, const T* p, const GruParams& o, int64_t H);
// From d_core_out: adds into d_enc and ig.memory (not on first steps); d is zeroed scratch.
template <typename T>
void gru_core_backward(GruActs<T>& d, T* d_enc, const T* d_core_out, const GruActs<T>& a,
                       const T* enc, const StepBatch<T>& b, int64_t row0, int64_t n, T* g,
                       const T* p, const GruParams& o, int64_t H, const InputGrads<T>& ig);

// ---- Heads: action logits and value from the core's output.
struct HeadParams {
  int64_t critic_w = 0, critic_b = 0, dist_w = 0, dist_b = 0;
};
HeadParams AddHeads(nn::ParamLayout& layout, const ModelConfig& c);

template <typename T>
void heads_forward(T* logits, T* value, const T* core_out, const T* p, const HeadParams& o,
                   int64_t n, int64_t H, int64_t A);
// Adds into d_core_out; either cotangent may be nullptr (zero).
template <typename T>
void heads_backward(T* d_core_out, T* g, const T* d_logits, const T* d_value, const T* core_out,
                    const T* p, const HeadParams& o, int64_t n, int64_t H, int64_t A);

}  // namespace srmt::model::parts
