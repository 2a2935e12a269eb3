// The SRMT actor-critic on Eigen: ResNet encoder, GPT-2 core over [memory, history, current]
// with cross-attention to the shared memory, mem_head, policy and value heads; ablation cores
// behind the same interface. Parameters use the reference PyTorch state_dict's names.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/nn/params.hpp"
#include "common/model/config.hpp"

namespace srmt::model {

// One batch of rows (agents x envs x steps); all pointers are views owned by the caller.
// shared_memory holds num_groups sets of shared_size memory vectors: for inference one set per
// environment (row -> env through `group`), for training one per stored step (or shared).
template <typename T>
struct StepBatch {
  int64_t rows = 0;
  const T* obs = nullptr;               // (rows, C, m, m)
  const T* memory = nullptr;            // (rows, H); ignored where first_step
  const T* history = nullptr;           // (rows, L, H), oldest first
  const uint8_t* first_step = nullptr;  // (rows); nullptr: none is a first step
  const T* shared_memory = nullptr;     // (num_groups, shared_size, H)
  int64_t num_groups = 0;
  int64_t shared_size = 0;
  const int32_t* group = nullptr;  // (rows) row -> shared-memory set; nullptr: set = row
};

// Outputs, written by the model into caller-owned buffers (any may be nullptr).
template <typename T>
struct StepOutputs {
  T* logits = nullptr;      // (rows, A)
  T* value = nullptr;       // (rows, 1)
  T* new_memory = nullptr;  // (rows, H); zeros for cores without memory
  T* encoding = nullptr;    // (rows, H): the encoder output, for the history FIFO
};

// Cotangents of the outputs (any may be nullptr = zero).
template <typename T>
struct StepCotangents {
  const T* d_logits = nullptr;      // (rows, A)
  const T* d_value = nullptr;       // (rows, 1)
  const T* d_new_memory = nullptr;  // (rows, H)
};

// Gradients of the float inputs (any may be nullptr = not wanted); ADDED into.
template <typename T>
struct InputGrads {
  T* memory = nullptr;         // (rows, H)
  T* history = nullptr;        // (rows, L, H)
  T* shared_memory = nullptr;  // (num_groups, shared_size, H)
};

// Data-parallel training over several processes (the learner over MPI): this process computes
// workers [first, first + count) of a step whose rows are split as a one-process TrainStep with
// `total` workers would split them, and `ordered_sum` joins every process's partial sums in
// worker order, so that every process ends with the one-process step's gradients, bit for bit.
template <typename T>
struct WorkerSlice {
  int first = 0;
  int count = 1;
  int total = 1;
  // (pointer, elements) of this process's running sums: the gradients' trainable prefix, then
  // the shared memory's key/value cotangents (absent for cores without shared memory).
  using Buffers = std::vector<std::pair<T*, int64_t>>;
  // Called once per step. It must, on every process but the first, overwrite `sums` with the
  // previous processes' sums; then call add_own(prefixed) (prefixed: false on the first
  // process), which adds this process's workers in order; hand the sums on to the next
  // process; and return with the last process's sums, the totals, in every process's `sums`.
  std::function<void(const Buffers& sums, const std::function<void(bool prefixed)>& add_own)>
      ordered_sum;
};

template <typename T>
struct Workspace;  // activations and their gradients, one contiguous buffer each
struct Offsets;    // where each parameter lives in the contiguous buffer

// The parameter layout a config gives (names, shapes, offsets), without allocating them: a
// checkpoint's tensors are checked against it before the model is built.
nn::ParamLayout LayoutOf(const ModelConfig& config);

template <typename T>
class SrmtModel {
 public:
  explicit SrmtModel(const ModelConfig& cfg);
  ~SrmtModel();
  SrmtModel(SrmtModel&&) noexcept;
  SrmtModel& operator=(SrmtModel&&) noexcept;

  const ModelConfig& config() const { return cfg_; }
  // Names and shapes of every parameter, as in the reference state_dict.
  const nn::ParamLayout& layout() const { return layout_; }
  std::vector<T>& params() { return params_; }
  const std::vector<T>& params() const { return params_; }
  std::vector<T>& grads() { return grads_; }
  void ZeroGrads();
  // Parameters that can ever receive a gradient lie in [0, trainable_prefix()): core.wpe is
  // last and only its first history_len + 2 rows are used.
  int64_t trainable_prefix() const;

  // The reference initialisation: orthogonal (gain 1) for every Conv2d/Linear weight, zero
  // biases, GPT-2 Conv1D weights N(0, 0.02), LayerNorm (1, 0), wpe N(0, 1), GRU U(+-1/sqrt(H)).
  void InitWeights(uint64_t seed);

  // Inference for all agents of all environments of a worker: no dropout, no caches kept.
  // shares > 0: the rows are split into that many contiguous shares, as that many workers
  // would split them, and the shares run on this process's threads, so that the outputs are
  // those of a process with `shares` threads whatever this one has (0: one share per thread).
  void Infer(const StepBatch<T>& batch, const StepOutputs<T>& out, int shares = 0);

  // Whole-batch training forward (keeps caches; dropout when `dropout` and cfg.dropout > 0)
  // and the matching backward, which ADDS parameter gradients into grads().
  void Forward(const StepBatch<T>& batch, const StepOutputs<T>& out, bool dropout,
               std::mt19937_64* rng);
  void Backward(const StepBatch<T>& batch, const StepCotangents<T>& cot,
                const InputGrads<T>& input_grads = {});

  // The learner's step: forward and backward chunk by chunk (bounded memory), rows split
  // over nn::NumThreads() workers with private gradients summed at the end. `loss` gets
  // each chunk's outputs (rows [row0, row0+n)) and writes d_logits (n,A) and d_value (n,1).
  // chunk_rows <= 0 picks a size that bounds activation memory. `loss` may be called
  // concurrently from several threads, for disjoint row ranges. With a `slice` (data parallel
  // over processes) this process computes only the slice's workers, `loss` is called for their
  // rows only, grads() must be zero on entry and holds the totals of every process on return.
  using ChunkLoss = std::function<void(int64_t row0, int64_t n, const T* logits, const T* value,
                                       T* d_logits, T* d_value)>;
  void TrainStep(const StepBatch<T>& batch, const ChunkLoss& loss, bool dropout,
                 std::mt19937_64* rng, int64_t chunk_rows = 0,
                 const WorkerSlice<T>* slice = nullptr);

  // Multiply-adds of one inference row, as computed (for GFLOP/s reports).
  double InferMacsPerRow(int64_t shared_size, double rows_per_group) const;

 private:
  void BuildLayout();
  int64_t AutoChunkRows() const;
  void CheckBatch(const StepBatch<T>& batch) const;
  int PrepareWorkers(int64_t rows);
  void StartBackward(const StepBatch<T>& batch, int workers);
  void ReduceGrads(int workers);
  void SharedKvForward(const StepBatch<T>& batch);
  void SharedKvBackward(const StepBatch<T>& batch, int workers, const InputGrads<T>& ig);
  // The shared memory's key/value projection, backward from the summed cotangents `dkvc`.
  void SharedKvParamBackward(const StepBatch<T>& batch, const T* dkvc, const InputGrads<T>& ig);
  void ChunkForward(const StepBatch<T>& batch, int64_t row0, int64_t n, const StepOutputs<T>& out,
                    Workspace<T>& ws, bool dropout, std::mt19937_64* rng);
  void ChunkBackward(const StepBatch<T>& batch, int64_t row0, int64_t n,
                     const StepCotangents<T>& cot, Workspace<T>& ws, const InputGrads<T>& ig);

  ModelConfig cfg_;
  nn::ParamLayout layout_;
  std::vector<T> params_, grads_;
  std::unique_ptr<Offsets> off_;
  std::vector<std::unique_ptr<Workspace<T>>> ws_;  // one per worker thread
  std::vector<T> kvc_;  // (G, N, 2H) the shared memory's cross-attention keys and values
  int forward_workers_ = 0;
};

extern template class SrmtModel<float>;
extern template class SrmtModel<double>;

}  // namespace srmt::model
