// The SRMT model's parts (parts.hpp): encoder, transformer core, GRU core, heads.

#include "common/model/parts.hpp"

#include <algorithm>
#include <string>

#include "common/nn/attention.hpp"
#include "common/nn/conv.hpp"
#include "common/nn/gru.hpp"
#include "common/nn/layers.hpp"
#include "common/nn/tensor.hpp"

namespace srmt::model::parts {

using nn::CMapMat;
using nn::CMapRow;
using nn::MapMat;
using nn::MapRow;

// ---- Encoder

EncoderParams AddEncoder(nn::ParamLayout& l, const ModelConfig& c) {
  const int64_t F = c.num_filters, H = c.hidden_size, m = c.obs_size;
  EncoderParams o;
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
  return o;
}

template <typename T>
void PlanEncoder(Arena<T>& ar, EncoderActs<T>& a, const ModelConfig& c, int64_t n) {
  const int64_t F = c.num_filters, H = c.hidden_size, mm = int64_t(c.obs_size) * c.obs_size;
  const int64_t k = c.num_res_blocks;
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
}

template <typename T>
void encoder_forward(EncoderActs<T>& a, const T* obs, const T* p, const EncoderParams& o,
                     const ModelConfig& c, int64_t n) {
  const int64_t C0 = c.obs_channels, m = c.obs_size, F = c.num_filters, H = c.hidden_size;
  const int64_t mm = m * m;
  nn::nchw_to_nhwc(a.x0, obs, n, C0, m, m);
  const nn::ConvAlgo algo = nn::ConvAlgo::kAuto;
  nn::conv3x3_forward(a.c[0], a.x0, p + o.conv0_w, p + o.conv0_b, n, m, m, C0, F, algo, c.compute);
  for (int i = 0; i < c.num_res_blocks; ++i) {
    nn::relu_forward(a.r1[i], a.c[i], n * mm * F);
    nn::conv3x3_forward(a.r2[i], a.r1[i], p + o.rb1_w[i], p + o.rb1_b[i], n, m, m, F, F, algo,
                        c.compute);
    nn::relu_forward(a.r2[i], a.r2[i], n * mm * F);
    nn::conv3x3_forward(a.c[i + 1], a.r2[i], p + o.rb2_w[i], p + o.rb2_b[i], n, m, m, F, F, algo,
                        c.compute);
    MapMat<T>(a.c[i + 1], n, mm * F) += CMapMat<T>(a.c[i], n, mm * F);
  }
  nn::relu_forward(a.f, a.c[c.num_res_blocks], n * mm * F);
  nn::nhwc_to_nchw(a.flat, a.f, n, F, m, m);
  nn::linear_forward(a.enc, a.flat, p + o.lin_w, p + o.lin_b, n, F * mm, H);
  nn::relu_forward(a.enc, a.enc, n * H);
}

template <typename T>
void encoder_backward(EncoderActs<T>& d, T* g, const EncoderActs<T>& a, const T* p,
                      const EncoderParams& o, const ModelConfig& c, int64_t n,
                      std::vector<T>& tmp) {
  const int64_t m = c.obs_size, F = c.num_filters, H = c.hidden_size, mm = m * m;
  tmp.assign(std::max<int64_t>(n * H, n * mm * F), T(0));
  nn::relu_backward(tmp.data(), d.enc, a.enc, n * H);
  nn::linear_backward(d.flat, g + o.lin_w, g + o.lin_b, tmp.data(), a.flat, p + o.lin_w, n, F * mm,
                      H);
  nn::nhwc_to_nchw_backward(d.f, d.flat, n, F, m, m);
  const int k = c.num_res_blocks;
  nn::relu_backward(d.c[k], d.f, a.f, n * mm * F);
  for (int i = k - 1; i >= 0; --i) {
    MapMat<T>(d.c[i], n, mm * F) += CMapMat<T>(d.c[i + 1], n, mm * F);
    nn::conv3x3_backward(d.r2[i], g + o.rb2_w[i], g + o.rb2_b[i], d.c[i + 1], a.r2[i],
                         p + o.rb2_w[i], n, m, m, F, F, nn::ConvAlgo::kAuto, c.compute);
    std::fill_n(tmp.data(), n * mm * F, T(0));
    nn::relu_backward(tmp.data(), d.r2[i], a.r2[i], n * mm * F);
    nn::conv3x3_backward(d.r1[i], g + o.rb1_w[i], g + o.rb1_b[i], tmp.data(), a.r1[i],
                         p + o.rb1_w[i], n, m, m, F, F, nn::ConvAlgo::kAuto, c.compute);
    nn::relu_backward(d.c[i], d.r1[i], a.r1[i], n * mm * F);
  }
  nn::conv3x3_backward(static_cast<T*>(nullptr), g + o.conv0_w, g + o.conv0_b, d.c[0], a.x0,
                       p + o.conv0_w, n, m, m, c.obs_channels, F, nn::ConvAlgo::kAuto, c.compute);
}

// ---- Transformer core

TransformerParams AddTransformer(nn::ParamLayout& l, const ModelConfig& c) {
  const int64_t H = c.hidden_size;
  const std::string p = "core.core_transformer.";
  TransformerParams o;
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
  return o;
}

void AddPositionEmbeddings(nn::ParamLayout& l, const ModelConfig& c, TransformerParams& o) {
  o.wpe = l.Add("core.wpe.weight", {c.max_position_embeddings, c.hidden_size});
}

template <typename T>
void PlanTransformerGroup(Arena<T>& ar, TransformerGroup<T>& g, const ModelConfig& c, int64_t rows,
                          int64_t Tk, int64_t S, bool cross, int64_t N, bool dropout) {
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

namespace {
// Kept tokens: the memory token (if any) and the last.
std::vector<int32_t> KeptTokens(bool mem, int64_t Tk) {
  return mem ? std::vector<int32_t>{0, int32_t(Tk - 1)} : std::vector<int32_t>{int32_t(Tk - 1)};
}
}  // namespace

template <typename T>
void transformer_group_forward(TransformerGroup<T>& g, T* core_out, T* memtok, const T* enc,
                               const GroupInputs<T>& in, const T* p, const TransformerParams& o,
                               const ModelConfig& c, double drop, std::mt19937_64* rng) {
  const StepBatch<T>& b = *in.batch;
  const std::vector<int32_t>& rows = *in.rows;
  const int64_t H = c.hidden_size, L = c.history_len, NH = c.num_heads, N = b.shared_size;
  const int64_t R = g.rows, Tk = g.T_, S = g.S;
  const bool mem = in.mem, cross = in.cross, dropping = drop > 0;
  // Tokens [memory?, history, current] plus position embeddings 0..Tk-1.
  for (int64_t i = 0; i < R; ++i) {
    const int64_t r = rows[i], gr = in.row0 + r;
    T* h = g.h0 + i * Tk * H;
    int64_t t = 0;
    if (mem) std::copy_n(b.memory + gr * H, H, h + (t++) * H);
    std::copy_n(b.history + gr * L * H, L * H, h + t * H);
    t += L;
    std::copy_n(enc + r * H, H, h + t * H);
    MapMat<T>(h, Tk, H) += CMapMat<T>(p + o.wpe, Tk, H);
  }
  nn::layernorm_forward(g.ln1, g.ln1_m, g.ln1_r, g.h0, p + o.ln1_w, p + o.ln1_b, R * Tk, H,
                        c.layer_norm_eps);
  std::vector<int32_t> sel = KeptTokens(mem, Tk);
  for (int64_t i = 0; i < R; ++i)
    for (int64_t s = 0; s < S; ++s) {
      std::copy_n(g.ln1 + (i * Tk + sel[s]) * H, H, g.lnsel + (i * S + s) * H);
      std::copy_n(g.h0 + (i * Tk + sel[s]) * H, H, g.h1 + (i * S + s) * H);
    }
  CMapMat<T> wc(p + o.cattn_w, H, 3 * H);
  MapMat<T> q(g.q, R * S, H);
  q.noalias() = CMapMat<T>(g.lnsel, R * S, H) * wc.leftCols(H);
  q.rowwise() += CMapRow<T>(p + o.cattn_b, H);
  MapMat<T> kv(g.kv, R * Tk, 2 * H);
  kv.noalias() = CMapMat<T>(g.ln1, R * Tk, H) * wc.rightCols(2 * H);
  kv.rowwise() += CMapRow<T>(p + o.cattn_b + H, 2 * H);
  nn::AttentionShape as{R, S, Tk, H, NH, H, S * H, 2 * H, Tk * 2 * H};
  nn::attention_forward(g.a, g.att, g.attm, g.q, g.kv, g.kv + H, nullptr, sel.data(), as, drop,
                        rng);
  nn::conv1d_forward(g.ap, g.a, p + o.cproj_w, p + o.cproj_b, R * S, H, H);
  if (dropping) nn::dropout_forward(g.ap, g.apm, g.ap, R * S * H, drop, *rng);
  MapMat<T>(g.h1, R * S, H) += CMapMat<T>(g.ap, R * S, H);
  if (cross) {
    std::copy_n(g.h1, R * S * H, g.h2);
    nn::layernorm_forward(g.lnc, g.lnc_m, g.lnc_r, g.h1, p + o.lnx_w, p + o.lnx_b, R * S, H,
                          c.layer_norm_eps);
    nn::conv1d_forward(g.qc, g.lnc, p + o.xq_w, p + o.xq_b, R * S, H, H);
    nn::AttentionShape xs{R, S, N, H, NH, H, S * H, 2 * H, N * 2 * H};
    nn::attention_forward(g.ca, g.catt, g.cattm, g.qc, in.kvc, in.kvc + H, in.sets,
                          static_cast<const int32_t*>(nullptr), xs, drop, rng);
    nn::conv1d_forward(g.cp, g.ca, p + o.xproj_w, p + o.xproj_b, R * S, H, H);
    if (dropping) nn::dropout_forward(g.cp, g.cpm, g.cp, R * S * H, drop, *rng);
    MapMat<T>(g.h2, R * S, H) += CMapMat<T>(g.cp, R * S, H);
  }
  nn::layernorm_forward(g.ln2, g.ln2_m, g.ln2_r, g.h2, p + o.ln2_w, p + o.ln2_b, R * S, H,
                        c.layer_norm_eps);
  nn::conv1d_forward(g.fc, g.ln2, p + o.fc_w, p + o.fc_b, R * S, H, 4 * H);
  nn::gelu_forward(g.gl, g.fc, R * S * 4 * H);
  nn::conv1d_forward(g.mo, g.gl, p + o.mproj_w, p + o.mproj_b, R * S, 4 * H, H);
  if (dropping) nn::dropout_forward(g.mo, g.mom, g.mo, R * S * H, drop, *rng);
  MapMat<T>(g.h3, R * S, H) = CMapMat<T>(g.h2, R * S, H) + CMapMat<T>(g.mo, R * S, H);
  nn::layernorm_forward(g.y, g.y_m, g.y_r, g.h3, p + o.lnf_w, p + o.lnf_b, R * S, H,
                        c.layer_norm_eps);
  for (int64_t i = 0; i < R; ++i) {
    std::copy_n(g.y + (i * S + S - 1) * H, H, core_out + rows[i] * H);
    std::copy_n(g.y + (i * S) * H, H, memtok + rows[i] * H);
  }
}

template <typename T>
void transformer_group_backward(TransformerGroup<T>& dg, T* d_enc, T* dkvc, const T* d_core_out,
                                const T* d_memtok, const TransformerGroup<T>& g,
                                const GroupInputs<T>& in, T* grads, const T* p,
                                const TransformerParams& o, const ModelConfig& c,
                                const InputGrads<T>& ig) {
  const StepBatch<T>& b = *in.batch;
  const std::vector<int32_t>& rows = *in.rows;
  const int64_t H = c.hidden_size, L = c.history_len, NH = c.num_heads, N = b.shared_size;
  const int64_t R = g.rows, Tk = g.T_, S = g.S;
  const bool mem = in.mem, cross = in.cross;
  T* gr_ = grads;
  std::vector<int32_t> sel = KeptTokens(mem, Tk);
  for (int64_t i = 0; i < R; ++i) {
    MapRow<T>(dg.y + (i * S + S - 1) * H, H) += CMapRow<T>(d_core_out + rows[i] * H, H);
    MapRow<T>(dg.y + (i * S) * H, H) += CMapRow<T>(d_memtok + rows[i] * H, H);
  }
  nn::layernorm_backward(dg.h3, gr_ + o.lnf_w, gr_ + o.lnf_b, dg.y, g.h3, p + o.lnf_w, g.y_m, g.y_r,
                         R * S, H);
  // h3 = h2 + dropout(mo)
  MapMat<T>(dg.h2, R * S, H) += CMapMat<T>(dg.h3, R * S, H);
  if (g.mom)
    nn::dropout_backward(dg.mo, dg.h3, g.mom, R * S * H);
  else
    std::copy_n(dg.h3, R * S * H, dg.mo);
  nn::conv1d_backward(dg.gl, gr_ + o.mproj_w, gr_ + o.mproj_b, dg.mo, g.gl, p + o.mproj_w, R * S,
                      4 * H, H);
  nn::gelu_backward(dg.fc, dg.gl, g.fc, R * S * 4 * H);
  nn::conv1d_backward(dg.ln2, gr_ + o.fc_w, gr_ + o.fc_b, dg.fc, g.ln2, p + o.fc_w, R * S, H,
                      4 * H);
  nn::layernorm_backward(dg.h2, gr_ + o.ln2_w, gr_ + o.ln2_b, dg.ln2, g.h2, p + o.ln2_w, g.ln2_m,
                         g.ln2_r, R * S, H);
  if (cross) {
    // h2 = h1 + dropout(cp); cp = c_proj(ca); ca = attn(qc, kvc); qc = q_attn(ln_c(h1))
    MapMat<T>(dg.h1, R * S, H) += CMapMat<T>(dg.h2, R * S, H);
    if (g.cpm)
      nn::dropout_backward(dg.cp, dg.h2, g.cpm, R * S * H);
    else
      std::copy_n(dg.h2, R * S * H, dg.cp);
    nn::conv1d_backward(dg.ca, gr_ + o.xproj_w, gr_ + o.xproj_b, dg.cp, g.ca, p + o.xproj_w, R * S,
                        H, H);
    nn::AttentionShape xs{R, S, N, H, NH, H, S * H, 2 * H, N * 2 * H};
    nn::attention_backward(dg.qc, dkvc, dkvc + H, dg.ca, g.catt, g.cattm, g.qc, in.kvc, in.kvc + H,
                           in.sets, static_cast<const int32_t*>(nullptr), xs);
    nn::conv1d_backward(dg.lnc, gr_ + o.xq_w, gr_ + o.xq_b, dg.qc, g.lnc, p + o.xq_w, R * S, H, H);
    nn::layernorm_backward(dg.h1, gr_ + o.lnx_w, gr_ + o.lnx_b, dg.lnc, g.h1, p + o.lnx_w, g.lnc_m,
                           g.lnc_r, R * S, H);
  }
  // h1 = h0[sel] + dropout(ap); ap = c_proj(a)
  if (g.apm)
    nn::dropout_backward(dg.ap, dg.h1, g.apm, R * S * H);
  else
    std::copy_n(dg.h1, R * S * H, dg.ap);
  nn::conv1d_backward(dg.a, gr_ + o.cproj_w, gr_ + o.cproj_b, dg.ap, g.a, p + o.cproj_w, R * S, H,
                      H);
  nn::AttentionShape as{R, S, Tk, H, NH, H, S * H, 2 * H, Tk * 2 * H};
  nn::attention_backward(dg.q, dg.kv, dg.kv + H, dg.a, g.att, g.attm, g.q, g.kv, g.kv + H,
                         static_cast<const int32_t*>(nullptr), sel.data(), as);
  CMapMat<T> wc(p + o.cattn_w, H, 3 * H);
  MapMat<T> dwc(gr_ + o.cattn_w, H, 3 * H);
  CMapMat<T> dq(dg.q, R * S, H), dkv(dg.kv, R * Tk, 2 * H);
  dwc.leftCols(H).noalias() += CMapMat<T>(g.lnsel, R * S, H).transpose() * dq;
  dwc.rightCols(2 * H).noalias() += CMapMat<T>(g.ln1, R * Tk, H).transpose() * dkv;
  nn::add_column_sums(gr_ + o.cattn_b, dg.q, R * S, H);
  nn::add_column_sums(gr_ + o.cattn_b + H, dg.kv, R * Tk, 2 * H);
  MapMat<T>(dg.lnsel, R * S, H).noalias() = dq * wc.leftCols(H).transpose();
  MapMat<T>(dg.ln1, R * Tk, H).noalias() = dkv * wc.rightCols(2 * H).transpose();
  for (int64_t i = 0; i < R; ++i)
    for (int64_t s = 0; s < S; ++s) {
      MapRow<T>(dg.ln1 + (i * Tk + sel[s]) * H, H) += CMapRow<T>(dg.lnsel + (i * S + s) * H, H);
      MapRow<T>(dg.h0 + (i * Tk + sel[s]) * H, H) += CMapRow<T>(dg.h1 + (i * S + s) * H, H);
    }
  nn::layernorm_backward(dg.h0, gr_ + o.ln1_w, gr_ + o.ln1_b, dg.ln1, g.h0, p + o.ln1_w, g.ln1_m,
                         g.ln1_r, R * Tk, H);
  // Tokens and position embeddings.
  T* dwpe = gr_ + o.wpe;
  for (int64_t i = 0; i < R; ++i) {
    const int64_t r = rows[i], gr = in.row0 + r;
    const T* dh = dg.h0 + i * Tk * H;
    MapMat<T>(dwpe, Tk, H) += CMapMat<T>(dh, Tk, H);
    int64_t t = 0;
    if (mem) {
      if (ig.memory) MapRow<T>(ig.memory + gr * H, H) += CMapRow<T>(dh, H);
      ++t;
    }
    if (ig.history) MapMat<T>(ig.history + gr * L * H, L, H) += CMapMat<T>(dh + t * H, L, H);
    t += L;
    MapRow<T>(d_enc + r * H, H) += CMapRow<T>(dh + t * H, H);
  }
}

template <typename T>
void memory_head_forward(T* new_memory, const T* memtok, const T* p, const TransformerParams& o,
                         int64_t n, int64_t H) {
  nn::linear_forward(new_memory, memtok, p + o.mem_head_w, static_cast<const T*>(nullptr), n, H, H);
}

template <typename T>
void memory_head_backward(T* d_memtok, T* g, const T* d_new_memory, const T* memtok, const T* p,
                          const TransformerParams& o, int64_t n, int64_t H) {
  nn::linear_backward(d_memtok, g + o.mem_head_w, static_cast<T*>(nullptr), d_new_memory, memtok,
                      p + o.mem_head_w, n, H, H);
}

// ---- GRU core

GruParams AddGru(nn::ParamLayout& l, const ModelConfig& c) {
  const int64_t H = c.hidden_size;
  GruParams o;
  o.wih = l.Add("core.core.weight_ih_l0", {3 * H, H});
  o.whh = l.Add("core.core.weight_hh_l0", {3 * H, H});
  o.bih = l.Add("core.core.bias_ih_l0", {3 * H});
  o.bhh = l.Add("core.core.bias_hh_l0", {3 * H});
  return o;
}

template <typename T>
void PlanGru(Arena<T>& ar, GruActs<T>& a, const ModelConfig& c, int64_t n) {
  const int64_t H = c.hidden_size;
  a.gi = ar.Take(n * 3 * H);
  a.gh = ar.Take(n * 3 * H);
  a.gr = ar.Take(n * H);
  a.gz = ar.Take(n * H);
  a.gn = ar.Take(n * H);
  a.hprev = ar.Take(n * H);
}

template <typename T>
void gru_core_forward(GruActs<T>& a, T* core_out, const T* enc, const StepBatch<T>& b, int64_t row0,
                      int64_t n, const T* p, const GruParams& o, int64_t H) {
  for (int64_t r = 0; r < n; ++r) {
    const int64_t gr = row0 + r;
    const bool first = b.first_step && b.first_step[gr];
    if (first)
      std::fill_n(a.hprev + r * H, H, T(0));
    else
      std::copy_n(b.memory + gr * H, H, a.hprev + r * H);
  }
  nn::gru_cell_forward(core_out, a.gi, a.gh, a.gr, a.gz, a.gn, enc, a.hprev, p + o.wih, p + o.bih,
                       p + o.whh, p + o.bhh, n, H);
}

template <typename T>
void gru_core_backward(GruActs<T>& d, T* d_enc, const T* d_core_out, const GruActs<T>& a,
                       const T* enc, const StepBatch<T>& b, int64_t row0, int64_t n, T* g,
                       const T* p, const GruParams& o, int64_t H, const InputGrads<T>& ig) {
  nn::gru_cell_backward(d_enc, d.hprev, g + o.wih, g + o.bih, g + o.whh, g + o.bhh, d.gi, d.gh,
                        d_core_out, a.gh, a.gr, a.gz, a.gn, enc, a.hprev, p + o.wih, p + o.whh, n,
                        H);
  if (ig.memory)
    for (int64_t r = 0; r < n; ++r) {
      const int64_t gr = row0 + r;
      if (b.first_step && b.first_step[gr]) continue;
      MapRow<T>(ig.memory + gr * H, H) += CMapRow<T>(d.hprev + r * H, H);
    }
}

// ---- Heads

HeadParams AddHeads(nn::ParamLayout& l, const ModelConfig& c) {
  const int64_t H = c.hidden_size;
  HeadParams o;
  o.critic_w = l.Add("critic_linear.weight", {1, H});
  o.critic_b = l.Add("critic_linear.bias", {1});
  o.dist_w = l.Add("action_parameterization.distribution_linear.weight", {c.num_actions, H});
  o.dist_b = l.Add("action_parameterization.distribution_linear.bias", {c.num_actions});
  return o;
}

template <typename T>
void heads_forward(T* logits, T* value, const T* core_out, const T* p, const HeadParams& o,
                   int64_t n, int64_t H, int64_t A) {
  nn::linear_forward(logits, core_out, p + o.dist_w, p + o.dist_b, n, H, A);
  nn::linear_forward(value, core_out, p + o.critic_w, p + o.critic_b, n, H, 1);
}

template <typename T>
void heads_backward(T* d_core_out, T* g, const T* d_logits, const T* d_value, const T* core_out,
                    const T* p, const HeadParams& o, int64_t n, int64_t H, int64_t A) {
  if (d_logits)
    nn::linear_backward(d_core_out, g + o.dist_w, g + o.dist_b, d_logits, core_out, p + o.dist_w, n,
                        H, A);
  if (d_value)
    nn::linear_backward(d_core_out, g + o.critic_w, g + o.critic_b, d_value, core_out,
                        p + o.critic_w, n, H, 1);
}

#define SRMT_PARTS_INSTANTIATE(T)                                                                  \
  template void PlanEncoder(Arena<T>&, EncoderActs<T>&, const ModelConfig&, int64_t);              \
  template void encoder_forward(EncoderActs<T>&, const T*, const T*, const EncoderParams&,         \
                                const ModelConfig&, int64_t);                                      \
  template void encoder_backward(EncoderActs<T>&, T*, const EncoderActs<T>&, const T*,             \
                                 const EncoderParams&, const ModelConfig&, int64_t,                \
                                 std::vector<T>&);                                                 \
  template void PlanTransformerGroup(Arena<T>&, TransformerGroup<T>&, const ModelConfig&, int64_t, \
                                     int64_t, int64_t, bool, int64_t, bool);                       \
  template void transformer_group_forward(                                                         \
      TransformerGroup<T>&, T*, T*, const T*, const GroupInputs<T>&, const T*,                     \
      const TransformerParams&, const ModelConfig&, double, std::mt19937_64*);                     \
  template void transformer_group_backward(TransformerGroup<T>&, T*, T*, const T*, const T*,       \
                                           const TransformerGroup<T>&, const GroupInputs<T>&, T*,  \
                                           const T*, const TransformerParams&, const ModelConfig&, \
                                           const InputGrads<T>&);                                  \
  template void memory_head_forward(T*, const T*, const T*, const TransformerParams&, int64_t,     \
                                    int64_t);                                                      \
  template void memory_head_backward(T*, T*, const T*, const T*, const T*,                         \
                                     const TransformerParams&, int64_t, int64_t);                  \
  template void PlanGru(Arena<T>&, GruActs<T>&, const ModelConfig&, int64_t);                      \
  template void gru_core_forward(GruActs<T>&, T*, const T*, const StepBatch<T>&, int64_t, int64_t, \
                                 const T*, const GruParams&, int64_t);                             \
  template void gru_core_backward(GruActs<T>&, T*, const T*, const GruActs<T>&, const T*,          \
                                  const StepBatch<T>&, int64_t, int64_t, T*, const T*,             \
                                  const GruParams&, int64_t, const InputGrads<T>&);                \
  template void heads_forward(T*, T*, const T*, const T*, const HeadParams&, int64_t, int64_t,     \
                              int64_t);                                                            \
  template void heads_backward(T*, T*, const T*, const T*, const T*, const T*, const HeadParams&,  \
                               int64_t, int64_t, int64_t);

SRMT_PARTS_INSTANTIATE(float)
SRMT_PARTS_INSTANTIATE(double)
#undef SRMT_PARTS_INSTANTIATE

}  // namespace srmt::model::parts
