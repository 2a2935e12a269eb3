// Serving srmt_eval's instances to agent processes.
#include "env_server/dds/serve_eval.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "env_server/eval/eval_sets.hpp"
#include "env_server/render/svg_animation.hpp"

namespace srmt::env {

std::vector<EvalInstance> SrmtEvalInstances(const EvalSetOptions& o) {
  if (o.obs_size % 2 != 1) {
    throw std::invalid_argument(fmt::format("model observation size {} is not odd", o.obs_size));
  }
  EnvConfig base;
  base.observation_type = ObservationType::kSrmt;
  base.path_planner = o.path_planner;
  std::vector<EvalInstance> instances =
      InstancesForSet(o.set, o.num_seeds, o.limit, base, o.lengths);
  for (auto& inst : instances) inst.config.obs_radius = o.obs_size / 2;
  return instances;
}

int MaxAgents(const std::vector<EvalInstance>& instances) {
  int n = 0;
  for (const auto& inst : instances) n = std::max(n, inst.config.ResolvedNumAgents());
  return n;
}

ServedEvaluation ServeEvaluation(transport::EnvServerChannels& channels,
                                 const std::vector<EvalInstance>& instances,
                                 const RemoteAgentsOptions& options,
                                 std::chrono::milliseconds wait_agents, int num_envs,
                                 std::function<void(int64_t, int32_t)> on_step) {
  const int E = std::max(1, std::min(num_envs, int(std::max<size_t>(1, instances.size()))));
  std::vector<std::vector<EvalInstance>> share(static_cast<size_t>(E));
  std::vector<std::vector<size_t>> global(static_cast<size_t>(E));  // share index -> instance index
  for (size_t i = 0; i < instances.size(); ++i) {
    share[i % size_t(E)].push_back(instances[i]);
    global[i % size_t(E)].push_back(i);
  }
  if (options.log) options.log->SetNumEnvs(E);
  std::vector<std::unique_ptr<RemoteAgentsPolicy>> policies;
  const auto wait_until = std::chrono::steady_clock::now() + wait_agents;
  for (int e = 0; e < E; ++e) {
    RemoteAgentsOptions o = options;
    o.env_id = e;
    policies.push_back(std::make_unique<RemoteAgentsPolicy>(channels, o));
    if (e == 0) policies.back()->on_step = on_step;
  }
  for (int e = 0; e < E; ++e) {
    const int n = MaxAgents(share[size_t(e)]);
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        wait_until - std::chrono::steady_clock::now());
    if (!policies[size_t(e)]->WaitForAgents(n, std::max(left, std::chrono::milliseconds(1)))) {
      throw std::runtime_error(
          fmt::format("env server: not all of {} agents of environment {} said hello within {} ms",
                      n, e, wait_agents.count()));
    }
  }
  EvalOptions eval;  // srmt_eval's defaults (actor::EvaluateSrmt), one thread per environment
  eval.num_threads = 1;
  std::vector<std::vector<EpisodeResult>> served(static_cast<size_t>(E));
  std::vector<std::exception_ptr> errors(static_cast<size_t>(E));
  auto serve = [&](int e) {
    try {
      served[size_t(e)] =
          RunEvaluation(share[size_t(e)], SharedPolicyFactory(*policies[size_t(e)]), eval);
    } catch (...) {
      errors[size_t(e)] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (int e = 1; e < E; ++e) threads.emplace_back(serve, e);
  serve(0);
  for (auto& t : threads) t.join();
  if (options.log) options.log->EndServing();
  for (const auto& err : errors) {
    if (err) std::rethrow_exception(err);
  }
  // Back into the centralised order: instance-major, each instance's seeds in order (each
  // environment served its instances in that order).
  std::vector<std::pair<EpisodeResult, int32_t>> tagged;  // (episode, its environment)
  for (int e = 0; e < E; ++e) {
    for (EpisodeResult ep : served[size_t(e)]) {
      ep.instance = global[size_t(e)][ep.instance];
      tagged.push_back({ep, e});
    }
  }
  std::stable_sort(tagged.begin(), tagged.end(), [](const auto& a, const auto& b) {
    return a.first.instance < b.first.instance;
  });
  ServedEvaluation out;
  for (const auto& [ep, e] : tagged) {
    out.episodes.push_back(ep);
    out.episode_env.push_back(e);
  }
  out.groups = Summarize(instances, out.episodes);
  for (const auto& p : policies) {
    const RemoteAgentsStats& s = p->stats();
    out.env_stats.push_back(s);
    out.stats.steps += s.steps;
    out.stats.missed += s.missed;
    out.stats.missed_gone += s.missed_gone;
    out.stats.resent += s.resent;
    out.stats.restarts += s.restarts;
    if (out.stats.missed_by_agent.size() < s.missed_by_agent.size())
      out.stats.missed_by_agent.resize(s.missed_by_agent.size(), 0);
    for (size_t i = 0; i < s.missed_by_agent.size(); ++i)
      out.stats.missed_by_agent[i] += s.missed_by_agent[i];
    out.stats.step_latency_us.insert(out.stats.step_latency_us.end(), s.step_latency_us.begin(),
                                     s.step_latency_us.end());
  }
  if (E == 1) out.stats.actions = out.env_stats[0].actions;
  return out;
}

namespace {

EpisodeFrame Frame(const Environment& env, const StepOutput& out) {
  EpisodeFrame f;
  f.positions = env.positions();
  f.targets = env.targets();
  f.active.assign(out.active.begin(), out.active.end());
  return f;
}

}  // namespace

Replayed ReplayEpisode(const Grid& grid, const EnvConfig& base, uint64_t seed,
                       std::span<const int32_t> actions) {
  EnvConfig config = base;
  config.seed = seed;
  Environment env(grid, config);
  EnvBuffers buffers(env.num_agents(), env.obs_radius());
  const StepOutput out = buffers.view();
  env.Reset(seed, out);
  Replayed r{EpisodeRecord{grid, env.obs_radius(), {Frame(env, out)}}, {}};
  const size_t A = size_t(env.num_agents());
  for (size_t at = 0; at + A <= actions.size() && !env.done(); at += A) {
    env.Step(actions.subspan(at, A), out);
    r.record.frames.push_back(Frame(env, out));
  }
  r.metrics = env.metrics();
  return r;
}

std::vector<std::string> RenderServedEpisodes(const std::vector<EvalInstance>& instances,
                                              const ServedEvaluation& served,
                                              const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  // Into each environment's actions: its episodes were served one after another, in order.
  std::vector<size_t> cursor(served.env_stats.size(), 0);
  for (size_t i = 0; i < served.episodes.size(); ++i) {
    const EpisodeResult& ep = served.episodes[i];
    const size_t e = size_t(served.episode_env.at(i));
    const std::vector<int32_t>& actions = served.env_stats.at(e).actions;
    const EvalInstance& inst = instances.at(ep.instance);
    const size_t n = size_t(ep.metrics.steps) * size_t(inst.config.ResolvedNumAgents());
    if (cursor[e] + n > actions.size()) {
      throw std::runtime_error("render: fewer recorded actions than served steps");
    }
    const Replayed r = ReplayEpisode(inst.grid, inst.config, ep.seed,
                                     std::span<const int32_t>(actions.data() + cursor[e], n));
    cursor[e] += n;
    const rollout::EpisodeMetrics& m = r.metrics;
    if (m.soc != ep.metrics.soc || m.steps != ep.metrics.steps || m.isr != ep.metrics.isr) {
      throw std::runtime_error(fmt::format(
          "render: episode {} replayed to SoC {} in {} steps, served SoC {} in {} steps", i, m.soc,
          m.steps, ep.metrics.soc, ep.metrics.steps));
    }
    const auto path = std::filesystem::path(dir) / fmt::format("episode-{}.svg", i);
    std::ofstream f(path);
    if (!f) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
    f << RenderSvg(r.record);
    files.push_back(path.string());
  }
  return files;
}

transport::ServerReplyMessage AnswerQuery(ServingLog& log,
                                          const transport::ServerRequestMessage& q) {
  transport::ServerReplyMessage r;
  r.client = q.client;
  r.request_id = q.request_id;
  if (q.kind == "reset") {
    log.RequestReset(q.env_id);
    r.ok = true;
    r.body =
        fmt::format("environment {}: its running episode starts again after this step", q.env_id);
    return r;
  }
  const auto episodes = log.Episodes();
  if (q.kind == "metrics") {
    nlohmann::json j;
    j["environments"] = log.num_envs();
    j["episodes"] = nlohmann::json::array();
    for (size_t i = 0; i < episodes.size(); ++i) {
      const auto& e = episodes[i];
      const rollout::EpisodeMetrics m = ReplayEpisode(e.grid, e.config, e.seed, e.actions).metrics;
      j["episodes"].push_back({{"index", i},
                               {"env_id", e.env_id},
                               {"episode", e.episode},
                               {"seed", e.seed},
                               {"agents", e.num_agents},
                               {"steps", m.steps},
                               {"finished", m.final},
                               {"restarted", e.restarted},
                               {"isr", m.isr},
                               {"csr", m.csr},
                               {"soc", m.soc},
                               {"makespan", m.makespan},
                               {"goals_reached", m.goals_reached}});
    }
    r.ok = true;
    r.body = j.dump();
    return r;
  }
  if (q.kind == "render") {
    if (episodes.empty()) throw std::runtime_error("render: no episode served yet");
    const int64_t i = q.episode < 0 ? int64_t(episodes.size()) - 1 : q.episode;
    if (i >= int64_t(episodes.size())) {
      throw std::runtime_error(
          fmt::format("render: no episode {} (served so far: {})", i, episodes.size()));
    }
    const auto& e = episodes[size_t(i)];
    r.ok = true;
    r.body = RenderSvg(ReplayEpisode(e.grid, e.config, e.seed, e.actions).record);
    return r;
  }
  throw std::runtime_error(fmt::format("unknown request '{}' (metrics, render, reset)", q.kind));
}

std::string DescribeStats(const RemoteAgentsStats& s) {
  std::string text = fmt::format("steps served: {}; missed agent-steps: {}; step inputs resent: {}",
                                 s.steps, s.missed, s.resent);
  if (s.missed_gone > 0)
    text += fmt::format("; of the missed, {} not waited for (agent gone by DDS liveliness)",
                        s.missed_gone);
  if (s.restarts > 0) text += fmt::format("; episodes reset by a client: {}", s.restarts);
  std::string by;
  for (size_t i = 0; i < s.missed_by_agent.size(); ++i) {
    if (s.missed_by_agent[i] > 0)
      by += fmt::format("{}agent {}: {}", by.empty() ? "" : ", ", i, s.missed_by_agent[i]);
  }
  if (!by.empty()) text += " (" + by + ")";
  if (!s.step_latency_us.empty()) {
    std::vector<double> v = s.step_latency_us;
    std::sort(v.begin(), v.end());
    text += fmt::format(
        "; step latency (observations out -> all actions in) median {:.0f} us, "
        "p90 {:.0f} us, max {:.0f} us over {} complete steps",
        v[v.size() / 2], v[v.size() * 9 / 10], v.back(), v.size());
  }
  return text;
}

}  // namespace srmt::env
