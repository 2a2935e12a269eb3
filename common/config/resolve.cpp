// ModelConfigFrom, ChunkShapeFrom, WorkerSeed.
#include "common/config/resolve.hpp"

#include "common/util/rng.hpp"

namespace srmt::config {

model::ModelConfig ModelConfigFrom(const Config& c) {
  // The preset's sizes are in c.model already (ApplyModelPreset at load); every size is
  // taken from the config.
  model::ModelConfig m;
  m.core = model::ParseCore(c.model.core);
  m.obs_size = int(2 * c.env.obs_radius + 1);
  m.num_filters = int(c.model.num_filters);
  m.num_res_blocks = int(c.model.num_res_blocks);
  m.hidden_size = int(c.model.hidden_size);
  m.num_heads = int(c.model.num_heads);
  m.history_len = int(c.model.history_len);
  m.max_position_embeddings = int(c.model.max_position_embeddings);
  m.dropout = c.model.dropout;
  m.compute = model::ParseCompute(c.model.compute);
  m.Validate();
  return m;
}

rollout::ChunkShape ChunkShapeFrom(const Config& c, const model::ModelConfig& m) {
  return {int32_t(c.sampling.rollout),
          int32_t(c.env.num_agents),
          m.obs_channels,
          m.obs_size,
          m.hidden_size,
          m.history_len,
          m.num_actions};
}

uint64_t WorkerSeed(const Config& c, int worker_id, int64_t session) {
  return util::DeriveSeed(uint64_t(c.experiment.seed),
                          uint64_t(1000 + int64_t(worker_id) + 100003 * session));
}

}  // namespace srmt::config
