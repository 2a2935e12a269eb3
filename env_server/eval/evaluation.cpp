// Parallel episode evaluation and its reports.
#include "env_server/eval/evaluation.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "env_server/env/policies.hpp"

namespace srmt::env {
namespace {

class BaselineEpisodePolicy : public EpisodePolicy {
 public:
  explicit BaselineEpisodePolicy(std::unique_ptr<Policy> policy) : policy_(std::move(policy)) {}
  void BeginEpisode(const Environment&, uint64_t seed) override { policy_->Reset(seed); }
  void Act(const Environment& env, const StepOutput&, std::span<int32_t> actions) override {
    policy_->Act(view_.Read(env), actions);
  }

 private:
  std::unique_ptr<Policy> policy_;
  PolicyView view_;
};

std::string Cell(const MeanCi& m, int precision) {
  if (m.n < 2) return fmt::format("{:.{}f}", m.mean, precision);
  return fmt::format("{:.{}f} ± {:.{}f}", m.mean, precision, m.ci95, precision);
}

// CSR of one-shot episodes: the rate with its Wilson interval, "0.950 [0.764, 0.991]".
std::string CsrCell(const GroupResult& g) {
  if (g.csr.n < 2) return fmt::format("{:.3f}", g.csr.mean);
  return fmt::format("{:.3f} [{:.3f}, {:.3f}]", g.csr.mean, g.csr_wilson.lo, g.csr_wilson.hi);
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  return out + "\"";
}

}  // namespace

void WrapperMetricsTracker::Begin(const Environment& env) {
  previous_ = env.positions();
  a_collisions_ = o_collisions_ = 0;
  density_sum_ = 0.0;
  density_steps_ = 0;
  AddDensity(env);
}

void WrapperMetricsTracker::Record(const Environment& env, std::span<const int32_t> actions) {
  const int n = env.num_agents();
  for (int i = 0; i < n; ++i) {
    const Pos now = env.position(i);
    // An agent that finished this step moved; one finished before acts no more.
    if (actions[size_t(i)] != 0 && now == previous_[size_t(i)]) {
      // The agent's own view decides, as in the wrapper: the padded map (edge ring included).
      const PaddedMap& padded = env.padded_map();
      if (padded.IsObstacle(padded.Pad(Move(now, actions[size_t(i)])))) {
        ++o_collisions_;
      } else {
        ++a_collisions_;
      }
    }
    previous_[size_t(i)] = now;
  }
  AddDensity(env);
}

void WrapperMetricsTracker::AddDensity(const Environment& env) {
  // Per agent: the agents in its window over the window's non-obstacle cells, on the map as
  // POGEMA pads it for radius r: the map, a ring of obstacles around it, free cells beyond.
  const Grid& grid = env.grid();
  const PaddedMap& padded = env.padded_map();
  const std::vector<float>& occupancy = env.occupancy();
  const int n = env.num_agents(), r = density_radius_;
  auto ring = [&grid](Pos q) {
    return q.r >= -1 && q.r <= grid.rows() && q.c >= -1 && q.c <= grid.cols();
  };
  double sum = 0.0;
  int counted = 0;
  for (int i = 0; i < n; ++i) {
    if (!env.is_active(i)) continue;
    const Pos p = env.position(i);
    int agents = 0, free = 0;
    for (int dr = -r; dr <= r; ++dr) {
      for (int dc = -r; dc <= r; ++dc) {
        const Pos q{p.r + dr, p.c + dc};
        if (grid.InBounds(q)) {
          if (grid.IsObstacle(q)) continue;
          ++free;
          agents += occupancy[size_t(padded.Pad(q))] != 0.0f;
        } else if (!ring(q)) {
          ++free;
        }
      }
    }
    sum += double(agents) / double(std::max(1, free));
    ++counted;
  }
  if (counted > 0) {
    density_sum_ += sum / counted;
    ++density_steps_;
  }
}

WrapperMetrics WrapperMetricsTracker::result() const {
  WrapperMetrics m;
  m.a_collisions = a_collisions_;
  m.o_collisions = o_collisions_;
  m.avg_agents_density = density_steps_ > 0 ? density_sum_ / double(density_steps_) : 0.0;
  return m;
}

EpisodePolicyFactory BaselinePolicyFactory(const std::string& name) {
  MakePolicy(name);  // validates the name now, not inside a worker thread
  return [name]() -> std::unique_ptr<EpisodePolicy> {
    return std::make_unique<BaselineEpisodePolicy>(MakePolicy(name));
  };
}

std::vector<EpisodeResult> RunEvaluation(std::span<const EvalInstance> instances,
                                         const EpisodePolicyFactory& factory,
                                         const EvalOptions& options) {
  // One job per (instance, seed), in instance order.
  struct Job {
    size_t instance;
    uint64_t seed;
  };
  std::vector<Job> job_list;
  for (size_t i = 0; i < instances.size(); ++i) {
    if (instances[i].fixed_seed) {
      job_list.push_back({i, instances[i].config.seed});
    } else {
      for (int s = 0; s < options.num_seeds; ++s) {
        job_list.push_back({i, options.seed_offset + uint64_t(s)});
      }
    }
  }
  const size_t jobs = job_list.size();
  std::vector<EpisodeResult> results(jobs);
  std::atomic<size_t> next{0};
  std::mutex error_mu;
  std::exception_ptr error;

  auto worker = [&]() {
    try {
      auto policy = factory();
      std::vector<int32_t> actions;
      while (true) {
        const size_t job = next.fetch_add(1);
        if (job >= jobs) break;
        const size_t inst = job_list[job].instance;
        const uint64_t seed = job_list[job].seed;
        const EvalInstance& instance = instances[inst];
        EnvConfig config = instance.config;
        config.seed = seed;
        Environment env(instance.grid, config);
        EnvBuffers buffers(env.num_agents(), env.obs_radius());
        const StepOutput out = buffers.view();
        using Clock = std::chrono::steady_clock;
        WrapperMetricsTracker wrapper;
        double runtime = 0.0;
        auto begin = [&]() {
          env.Reset(seed, out);
          const auto t0 = Clock::now();
          policy->BeginEpisode(env, seed);
          runtime = std::chrono::duration<double>(Clock::now() - t0).count();
          wrapper.Begin(env);
        };
        begin();
        actions.assign(size_t(env.num_agents()), 0);
        while (!env.done()) {
          const auto t0 = Clock::now();
          policy->Act(env, out, actions);
          runtime += std::chrono::duration<double>(Clock::now() - t0).count();
          env.Step(actions, out);
          wrapper.Record(env, actions);
          if (policy->RestartEpisode()) begin();
        }
        results[job] = EpisodeResult{inst, seed, env.metrics(), wrapper.result()};
        results[job].wrapper.runtime = runtime;
      }
    } catch (...) {
      std::lock_guard lock(error_mu);
      if (!error) error = std::current_exception();
      next.store(jobs);  // stop the other workers early
    }
  };

  const int threads =
      std::max(1, std::min<int>(options.num_threads, int(std::max<size_t>(1, jobs))));
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
  return results;
}

std::vector<GroupResult> Summarize(std::span<const EvalInstance> instances,
                                   std::span<const EpisodeResult> episodes) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const EpisodeResult*>> by_group;
  std::map<std::string, double> x_of;
  std::map<std::string, bool> lifelong_of;
  for (const auto& inst : instances) {
    if (!by_group.count(inst.group)) {
      order.push_back(inst.group);
      by_group[inst.group];
      x_of[inst.group] = inst.x;
      lifelong_of[inst.group] = inst.config.on_target == OnTarget::kRestart;
    }
  }
  for (const auto& e : episodes) by_group[instances[e.instance].group].push_back(&e);
  std::vector<GroupResult> out;
  for (const auto& name : order) {
    const auto& eps = by_group[name];
    std::vector<double> isr, csr, soc, makespan, tp, runtime;
    for (const EpisodeResult* e : eps) {
      runtime.push_back(e->wrapper.runtime);
      isr.push_back(e->metrics.isr);
      csr.push_back(e->metrics.csr);
      soc.push_back(double(e->metrics.soc));
      makespan.push_back(double(e->metrics.makespan));
      tp.push_back(e->metrics.avg_throughput);
    }
    GroupResult g{name,
                  x_of[name],
                  int(eps.size()),
                  MeanWithCi(isr),
                  MeanWithCi(csr),
                  MeanWithCi(soc),
                  MeanWithCi(makespan),
                  MeanWithCi(tp),
                  MeanWithCi(runtime),
                  lifelong_of[name]};
    g.csr_wilson = CountSuccesses(csr, 0.5).ci;  // CSR of an episode is exactly 0 or 1
    out.push_back(std::move(g));
  }
  return out;
}

std::string EvalContext::Describe() const {
  std::vector<std::string> parts;
  if (!policy.empty()) parts.push_back("policy " + policy);
  if (!weights.empty()) parts.push_back(weights);
  if (!actions.empty()) parts.push_back("actions " + actions);
  if (!set.empty()) parts.push_back("set " + set);
  if (seeds > 0)
    parts.push_back(fmt::format("{} seed{} per instance", seeds, seeds == 1 ? "" : "s"));
  if (!extra.empty()) parts.push_back(extra);
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : " | ") + p;
  return out;
}

void PrintTable(std::ostream& os, std::span<const GroupResult> groups, const EvalContext& context) {
  const std::string described = context.Describe();
  if (!described.empty()) fmt::print(os, "{}\n", described);
  bool any_lifelong = false, any_one_shot = false;
  for (const auto& g : groups) (g.lifelong ? any_lifelong : any_one_shot) = true;
  size_t w = 5;
  for (const auto& g : groups) w = std::max(w, g.group.size());
  std::string head = fmt::format("{:<{}} {:>4}", "group", w, "n");
  if (any_one_shot) {
    head +=
        fmt::format("  {:>15}  {:>20}  {:>19}  {:>17}", "ISR", "CSR [Wilson]", "SoC", "makespan");
  }
  if (any_lifelong) head += fmt::format("  {:>17}", "throughput");
  fmt::print(os, "{}\n", head);
  for (const auto& g : groups) {
    std::string row = fmt::format("{:<{}} {:>4}", g.group, w, g.episodes);
    if (any_one_shot) {
      row += g.lifelong ? fmt::format("  {:>15}  {:>20}  {:>19}  {:>17}", "-", "-", "-", "-")
                        : fmt::format("  {:>15}  {:>20}  {:>19}  {:>17}", Cell(g.isr, 3),
                                      CsrCell(g), Cell(g.soc, 1), Cell(g.makespan, 1));
    }
    if (any_lifelong) row += fmt::format("  {:>17}", g.lifelong ? Cell(g.throughput, 4) : "-");
    fmt::print(os, "{}\n", row);
  }
}

void WriteCsv(std::ostream& os, std::span<const GroupResult> groups, const EvalContext& context) {
  os << "group,x,episodes,isr,isr_ci95,csr,csr_ci95,soc,soc_ci95,makespan,makespan_ci95,"
        "throughput,throughput_ci95,lifelong,policy,weights,actions,set,seeds,csr_lo,csr_hi\n";
  auto ci = [](const MeanCi& m) { return m.n >= 2 ? fmt::format("{:.6g}", m.ci95) : ""; };
  for (const auto& g : groups) {
    const bool wilson = !g.lifelong && g.csr.n >= 2;
    fmt::print(
        os, "{},{},{},{:.6g},{},{:.6g},{},{:.6g},{},{:.6g},{},{:.6g},{},{},{},{},{},{},{},{},{}\n",
        CsvField(g.group), g.x, g.episodes, g.isr.mean, ci(g.isr), g.csr.mean, ci(g.csr),
        g.soc.mean, ci(g.soc), g.makespan.mean, ci(g.makespan), g.throughput.mean, ci(g.throughput),
        g.lifelong ? 1 : 0, CsvField(context.policy), CsvField(context.weights),
        CsvField(context.actions), CsvField(context.set), context.seeds,
        wilson ? fmt::format("{:.6g}", g.csr_wilson.lo) : "",
        wilson ? fmt::format("{:.6g}", g.csr_wilson.hi) : "");
  }
}

std::string ToJson(std::span<const GroupResult> groups, const EvalContext& context) {
  nlohmann::ordered_json doc;
  doc["context"] = {{"policy", context.policy},   {"weights", context.weights},
                    {"actions", context.actions}, {"set", context.set},
                    {"seeds", context.seeds},     {"extra", context.extra}};
  doc["groups"] = nlohmann::ordered_json::array();
  for (const auto& g : groups) {
    nlohmann::ordered_json j = {
        {"group", g.group}, {"x", g.x}, {"episodes", g.episodes}, {"lifelong", g.lifelong}};
    // The CI only where there are two samples or more (null otherwise).
    for (const auto& [key, m] : {std::pair<const char*, const MeanCi*>{"isr", &g.isr},
                                 {"csr", &g.csr},
                                 {"soc", &g.soc},
                                 {"makespan", &g.makespan},
                                 {"throughput", &g.throughput}}) {
      j[key] = m->mean;
      j[std::string(key) + "_ci95"] =
          m->n >= 2 ? nlohmann::ordered_json(m->ci95) : nlohmann::ordered_json(nullptr);
    }
    // One-shot CSR: the Wilson interval of the episodes' success (null where n < 2).
    const bool wilson = !g.lifelong && g.csr.n >= 2;
    j["csr_lo"] =
        wilson ? nlohmann::ordered_json(g.csr_wilson.lo) : nlohmann::ordered_json(nullptr);
    j["csr_hi"] =
        wilson ? nlohmann::ordered_json(g.csr_wilson.hi) : nlohmann::ordered_json(nullptr);
    doc["groups"].push_back(std::move(j));
  }
  return doc.dump();
}

std::vector<GroupResult> GroupsFromJson(const std::string& text, const std::string& source,
                                        EvalContext* context) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) throw std::invalid_argument(source + ": not valid JSON");
  const nlohmann::json* groups = &doc;
  if (doc.is_object()) {
    if (!doc.contains("groups") || !doc["groups"].is_array()) {
      throw std::invalid_argument(source + ": no \"groups\" array (not an evaluation table)");
    }
    groups = &doc["groups"];
    if (context != nullptr && doc.contains("context") && doc["context"].is_object()) {
      const auto& c = doc["context"];
      context->policy = c.value("policy", "");
      context->weights = c.value("weights", "");
      context->actions = c.value("actions", "");
      context->set = c.value("set", "");
      context->seeds = c.value("seeds", 0);
      context->extra = c.value("extra", "");
    }
  } else if (!doc.is_array()) {
    throw std::invalid_argument(source + ": not an evaluation table");
  }
  std::vector<GroupResult> out;
  for (const auto& g : *groups) {
    if (!g.is_object() || !g.contains("x") || !g["x"].is_number()) {
      throw std::invalid_argument(source + ": a group without a numeric \"x\"");
    }
    GroupResult r;
    r.group = g.value("group", "");
    r.x = g["x"].get<double>();
    r.episodes = g.value("episodes", 0);
    r.lifelong = g.value("lifelong", false);
    auto read = [&](const char* key, MeanCi& m) {
      m.n = r.episodes;
      if (g.contains(key) && g[key].is_number()) m.mean = g[key].get<double>();
      const std::string ci = std::string(key) + "_ci95";
      if (g.contains(ci) && g[ci].is_number()) {
        m.ci95 = g[ci].get<double>();
      } else {
        m.n = std::min(m.n, 1);  // no interval given: none drawn
      }
    };
    read("isr", r.isr);
    read("csr", r.csr);
    read("soc", r.soc);
    read("makespan", r.makespan);
    read("throughput", r.throughput);
    if (g.contains("csr_lo") && g["csr_lo"].is_number() && g.contains("csr_hi") &&
        g["csr_hi"].is_number()) {
      r.csr_wilson = {g["csr_lo"].get<double>(), g["csr_hi"].get<double>()};
    } else {  // older tables: the t-interval, as they were drawn
      r.csr_wilson = {r.csr.mean - r.csr.ci95, r.csr.mean + r.csr.ci95};
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace srmt::env
