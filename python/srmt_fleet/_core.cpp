// srmt_fleet._core: the environment, its vectorised pool, the baselines, the trained SRMT and
// the LMAPF suite, bound for Python (pybind11, numpy). The Python layer (srmt_fleet/*.py) gives
// them POGEMA's API; this file only converts.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "actor/eval/policy_eval.hpp"
#include "actor/srmt_policy.hpp"
#include "common/model/checkpoint.hpp"
#include "common/util/data_dir.hpp"
#include "env_server/benchmark/lmapf_suite.hpp"
#include "env_server/env/env_pool.hpp"
#include "env_server/env/environment.hpp"
#include "env_server/env/policies.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "env_server/eval/evaluation.hpp"
#include "env_server/eval/stats.hpp"
#include "env_server/map/map_registry.hpp"

namespace py = pybind11;

namespace srmt::python {
namespace {

using env::Pos;

std::vector<Pos> ToPositions(const py::handle& value, const std::string& key) {
  std::vector<Pos> out;
  for (const py::handle item : value) {
    const auto pair = item.cast<std::vector<int>>();
    if (pair.size() != 2) throw py::value_error(key + ": every position is (row, col)");
    out.push_back({pair[0], pair[1]});
  }
  return out;
}

// `base` with POGEMA's GridConfig keys (and ours) set from `options`; an unknown key, or one
// outside `only` when it is given, is refused by name.
env::EnvConfig ApplyOptions(env::EnvConfig c, const py::dict& options,
                            const std::vector<std::string>& only = {}) {
  for (const auto& [key_handle, value] : options) {
    const auto key = key_handle.cast<std::string>();
    if (value.is_none()) continue;
    if (!only.empty() && std::find(only.begin(), only.end(), key) == only.end()) {
      throw py::value_error("an instance's option '" + key + "' cannot be changed");
    }
    if (key == "obs_radius") {
      c.obs_radius = value.cast<int>();
    } else if (key == "collision_system") {
      c.collision_system = env::ParseCollisionSystem(value.cast<std::string>());
    } else if (key == "on_target") {
      c.on_target = env::ParseOnTarget(value.cast<std::string>());
    } else if (key == "max_episode_steps") {
      c.max_episode_steps = value.cast<int>();
    } else if (key == "seed") {
      const auto seed = value.cast<int64_t>();
      if (seed < 0) throw py::value_error("seed must be >= 0, not " + std::to_string(seed));
      c.seed = uint64_t(seed);
    } else if (key == "num_agents") {
      c.num_agents = value.cast<int>();
    } else if (key == "agents_xy") {
      c.agents_xy = ToPositions(value, key);
    } else if (key == "targets_xy") {
      for (const py::handle agent : value) {
        const py::list goals = py::list(py::reinterpret_borrow<py::object>(agent));
        // One goal (row, col) or a sequence of goals.
        if (goals.size() == 2 && py::isinstance<py::int_>(goals[0])) {
          c.targets_xy.push_back(ToPositions(py::make_tuple(goals), key));
        } else {
          c.targets_xy.push_back(ToPositions(goals, key));
        }
      }
    } else if (key == "observation_type") {
      c.observation_type = env::ParseObservationType(value.cast<std::string>());
    } else if (key == "reward_type") {
      c.reward_type = env::ParseRewardType(value.cast<std::string>());
    } else if (key == "path_planner") {
      c.path_planner = env::ParsePathPlanner(value.cast<std::string>());
    } else if (key == "pogema_version") {
      c.pogema_version = env::ParsePogemaVersion(py::str(value).cast<std::string>());
    } else if (key == "episode_obs_radius") {
      c.episode_obs_radius = value.cast<int>();
    } else {
      throw py::value_error("unknown environment option '" + key + "'");
    }
  }
  return c;
}

env::EnvConfig ConfigFromDict(const py::dict& options) { return ApplyOptions({}, options); }

py::dict MetricsDict(const rollout::EpisodeMetrics& m) {
  py::dict d;
  d["ISR"] = m.isr;
  d["CSR"] = m.csr;
  d["SoC"] = m.soc;
  d["makespan"] = m.makespan;
  d["ep_length"] = m.ep_length;
  d["goals_reached"] = m.goals_reached;
  d["avg_throughput"] = m.avg_throughput;
  d["steps"] = m.steps;
  return d;
}

py::array_t<int32_t> PositionsArray(const std::vector<Pos>& ps) {
  py::array_t<int32_t> a({py::ssize_t(ps.size()), py::ssize_t(2)});
  auto v = a.mutable_unchecked<2>();
  for (size_t i = 0; i < ps.size(); ++i) {
    v(py::ssize_t(i), 0) = ps[i].r;
    v(py::ssize_t(i), 1) = ps[i].c;
  }
  return a;
}

// A numpy view of `n` elements at `data` shaped `shape`, kept alive by `owner`.
template <typename T>
py::array View(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  py::array_t<T> a(shape, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return std::move(a);
}

std::vector<int32_t> ToActions(const py::handle& actions, size_t expected) {
  auto a = py::array_t<int32_t, py::array::c_style | py::array::forcecast>::ensure(actions);
  if (!a) throw py::type_error("actions must be a sequence of ints");
  if (size_t(a.size()) != expected) {
    throw py::value_error("expected " + std::to_string(expected) + " actions, got " +
                          std::to_string(a.size()));
  }
  return {a.data(), a.data() + a.size()};
}

const env::MapRegistry& BenchmarkMaps() {
  static const env::MapRegistry maps = [] {
    env::MapRegistry r;
    const auto dir = util::DataDir() / "pogema-benchmark";
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.size() > 10 && name.ends_with("-maps.yaml")) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) r.LoadFile(f);
    return r;
  }();
  return maps;
}

// One environment and its buffers.
class Env {
 public:
  Env(const std::string& map, const py::dict& options)
      : env_(env::Grid::FromString(map), ConfigFromDict(options)),
        buffers_(env_.num_agents(), env_.obs_radius()) {}
  explicit Env(const env::EvalInstance& instance, const py::dict& overrides)
      : env_(instance.grid, Overridden(instance.config, overrides)),
        buffers_(env_.num_agents(), env_.obs_radius()) {}

  void Reset(std::optional<int64_t> seed) {
    if (seed) {
      if (*seed < 0) throw py::value_error("seed must be >= 0");
      env_.Reset(uint64_t(*seed), buffers_.view());
    } else {
      env_.Reset(buffers_.view());
    }
    wrapper_ = env::WrapperMetricsTracker();
    wrapper_.Begin(env_);
  }
  void Step(const py::handle& actions) {
    const auto a = ToActions(actions, size_t(env_.num_agents()));
    env_.Step(a, buffers_.view());
    wrapper_.Record(env_, a);
  }
  // The episode's metrics and the benchmark wrappers' (collisions, agent density).
  py::dict Metrics() const {
    py::dict d = MetricsDict(env_.metrics());
    const env::WrapperMetrics w = wrapper_.result();
    d["a_collisions"] = w.a_collisions;
    d["o_collisions"] = w.o_collisions;
    d["avg_agents_density"] = w.avg_agents_density;
    return d;
  }
  const env::Environment& environment() const { return env_; }
  env::StepOutput output() { return buffers_.view(); }
  env::EnvBuffers& buffers() { return buffers_; }

 private:
  // A policy's view of an instance: only what the policy sees may change, not the episode.
  static env::EnvConfig Overridden(const env::EnvConfig& base, const py::dict& overrides) {
    return ApplyOptions(base, overrides,
                        {"obs_radius", "observation_type", "path_planner", "reward_type"});
  }

  env::Environment env_;
  env::EnvBuffers buffers_;
  env::WrapperMetricsTracker wrapper_;
};

class BatchEnv {
 public:
  BatchEnv(const std::vector<std::string>& maps, const py::dict& options, int num_envs,
           int num_threads, int64_t seed, bool auto_reset)
      : pool_(Pool(num_envs, num_threads, seed, auto_reset), Grids(maps), ConfigFromDict(options)) {
  }
  env::EnvPool& pool() { return pool_; }
  void Step(const py::handle& actions) {
    const auto a = ToActions(actions, size_t(pool_.num_envs()) * size_t(pool_.num_agents()));
    py::gil_scoped_release release;  // the pool's threads step; Python threads may run
    pool_.Step(a);
  }

 private:
  static env::PoolConfig Pool(int n, int t, int64_t seed, bool auto_reset) {
    if (seed < 0) throw py::value_error("seed must be >= 0");
    env::PoolConfig p;
    p.num_envs = n;
    p.num_threads = t;
    p.seed = uint64_t(seed);
    p.auto_reset = auto_reset;
    return p;
  }
  static std::vector<env::Grid> Grids(const std::vector<std::string>& maps) {
    std::vector<env::Grid> grids;
    for (const auto& m : maps) grids.push_back(env::Grid::FromString(m));
    return grids;
  }
  env::EnvPool pool_;
};

// A baseline policy acting on an environment's state or on POGEMA's (map, positions, goals).
class Baseline {
 public:
  Baseline(const std::string& name, uint64_t seed) : policy_(env::MakePolicy(name, seed)) {}
  void Reset(uint64_t seed) { policy_->Reset(seed); }
  py::array_t<int32_t> Act(const Env& e) {
    const env::PolicyInput in = view_.Read(e.environment());
    return Run(in);
  }
  py::array_t<int32_t> ActOnState(const std::string& map, const py::handle& positions,
                                  const py::handle& targets, std::optional<py::handle> active,
                                  const std::string& collision_system, int obs_radius) {
    if (!grid_ || grid_text_ != map) {
      grid_ = std::make_unique<env::Grid>(env::Grid::FromString(map));
      grid_text_ = map;
    }
    positions_ = ToPositions(positions, "positions");
    targets_ = ToPositions(targets, "targets");
    if (targets_.size() != positions_.size()) {
      throw py::value_error("as many targets as positions are needed");
    }
    active_.assign(positions_.size(), 1);
    if (active && !active->is_none()) {
      const auto a = active->cast<std::vector<int>>();
      if (a.size() != positions_.size()) throw py::value_error("one active flag per agent");
      for (size_t i = 0; i < a.size(); ++i) active_[i] = a[i] != 0 ? 1 : 0;
    }
    env::PolicyInput in{
        *grid_,    positions_, targets_, active_, env::ParseCollisionSystem(collision_system),
        obs_radius};
    return Run(in);
  }

 private:
  py::array_t<int32_t> Run(const env::PolicyInput& in) {
    py::array_t<int32_t> actions(py::ssize_t(in.positions.size()));
    policy_->Act(in, std::span<int32_t>(actions.mutable_data(), size_t(actions.size())));
    return actions;
  }
  std::unique_ptr<env::Policy> policy_;
  env::PolicyView view_;
  std::unique_ptr<env::Grid> grid_;
  std::string grid_text_;
  std::vector<Pos> positions_, targets_;
  std::vector<uint8_t> active_;
};

// The trained SRMT: memory, history and shared memory carried between steps of an episode.
class Srmt {
 public:
  Srmt(const std::string& checkpoint, bool greedy, uint64_t seed, float temperature,
       const std::string& path_planner)
      : model_(model::LoadCheckpoint<float>(checkpoint)),
        path_planner_(path_planner),
        policy_(model_.config(), model_.params(), greedy, seed, temperature) {
    env::ParsePathPlanner(path_planner, "path_planner");
    if (model_.config().obs_size % 2 != 1) throw py::value_error("model observation size is even");
  }
  // What an environment must give this policy.
  py::dict EnvOptions() const {
    py::dict d;
    d["obs_radius"] = model_.config().obs_size / 2;
    d["observation_type"] = "srmt";
    d["path_planner"] = path_planner_;
    return d;
  }
  void BeginEpisode(Env& e, std::optional<int64_t> seed) {
    Check(e);
    policy_.BeginEpisode(e.environment(), seed ? uint64_t(*seed) : e.environment().episode_seed());
  }
  py::array_t<int32_t> Act(Env& e) {
    Check(e);
    py::array_t<int32_t> actions(e.environment().num_agents());
    policy_.Act(e.environment(), e.output(),
                std::span<int32_t>(actions.mutable_data(), size_t(actions.size())));
    return actions;
  }

 private:
  void Check(const Env& e) const {
    const auto& c = e.environment().config();
    if (c.observation_type != env::ObservationType::kSrmt ||
        c.obs_radius != model_.config().obs_size / 2) {
      throw py::value_error("the environment must have observation_type='srmt' and obs_radius=" +
                            std::to_string(model_.config().obs_size / 2) +
                            " for this checkpoint (env_options())");
    }
  }
  model::SrmtModel<float> model_;
  std::string path_planner_;
  actor::SrmtEpisodePolicy policy_;
};

py::dict RunLmapf(const std::string& set, const std::string& out, const std::string& baseline,
                  const std::string& checkpoint, const std::string& path_planner, float temperature,
                  bool greedy, uint64_t seed, int limit, int threads, const std::string& method) {
  actor::PolicyEvalOptions options;
  options.checkpoint = checkpoint;
  options.baseline = baseline;
  options.path_planner = path_planner;
  options.temperature = temperature;
  options.greedy = greedy;
  options.seed = seed;
  options.num_threads = threads;
  options.limit = limit;
  env::LmapfSuiteOptions suite;
  suite.sets = {set};
  suite.limit = limit;
  suite.num_threads = threads;
  suite.data_dir = util::DataDir();
  suite.out_dir = out;
  suite.method = method;
  std::ostringstream log;
  {
    py::gil_scoped_release release;
    actor::EvaluateLmapfSuite(options, suite, log);
  }
  py::dict d;
  d["log"] = log.str();
  d["results"] = (std::filesystem::path(out) / env::FindLmapfSet(set).id).string();
  return d;
}

}  // namespace
}  // namespace srmt::python

PYBIND11_MODULE(_core, m) {
  using namespace srmt;
  using namespace srmt::python;
  m.doc() = "SRMT fleet's C++ core (environment, pool, policies, LMAPF suite)";

  m.def(
      "benchmark_map", [](const std::string& name) { return BenchmarkMaps().Get(name).ToString(); },
      "A pogema-benchmark map by name, as a string ('.' free, '#' obstacle).");
  m.def("benchmark_map_names", [] { return BenchmarkMaps().Names(); });
  m.def("data_dir", [] { return util::DataDir().string(); });
  m.def("baseline_names", [] { return env::BaselinePolicyNames(); });

  py::class_<env::EvalInstance>(m, "Instance")
      .def_readonly("map_name", &env::EvalInstance::map_name)
      .def_property_readonly("map", [](const env::EvalInstance& i) { return i.grid.ToString(); })
      .def_property_readonly(
          "num_agents", [](const env::EvalInstance& i) { return i.config.ResolvedNumAgents(); })
      .def_property_readonly("seed", [](const env::EvalInstance& i) { return i.config.seed; })
      .def_property_readonly("max_episode_steps",
                             [](const env::EvalInstance& i) { return i.config.max_episode_steps; })
      .def_property_readonly("on_target", [](const env::EvalInstance& i) {
        return std::string(env::ToString(i.config.on_target));
      });
  m.def(
      "lmapf_instances",
      [](const std::string& set, int limit) {
        const auto& s = env::FindLmapfSet(set);
        return env::BenchmarkInstances(util::DataDir() / "pogema-benchmark" / s.config, limit);
      },
      py::arg("set"), py::arg("limit") = 0);

  py::class_<Env>(m, "Env")
      .def(py::init<const std::string&, const py::dict&>(), py::arg("map"), py::arg("options"))
      .def(py::init<const env::EvalInstance&, const py::dict&>(), py::arg("instance"),
           py::arg("overrides") = py::dict())
      .def("reset", &Env::Reset, py::arg("seed") = py::none())
      .def("step", &Env::Step)
      .def_property_readonly("num_agents",
                             [](const Env& e) { return e.environment().num_agents(); })
      .def_property_readonly("obs_radius",
                             [](const Env& e) { return e.environment().obs_radius(); })
      .def_property_readonly("elapsed_steps",
                             [](const Env& e) { return e.environment().elapsed_steps(); })
      .def_property_readonly("done", [](const Env& e) { return e.environment().done(); })
      .def_property_readonly("episode_seed",
                             [](const Env& e) { return e.environment().episode_seed(); })
      .def_property_readonly("map", [](const Env& e) { return e.environment().grid().ToString(); })
      .def("positions", [](const Env& e) { return PositionsArray(e.environment().positions()); })
      .def("targets", [](const Env& e) { return PositionsArray(e.environment().targets()); })
      .def("lifelong_targets",
           [](const Env& e) {
             py::list out;
             for (const auto& goals : e.environment().LifelongTargets())
               out.append(PositionsArray(goals));
             return out;
           })
      .def("metrics", &Env::Metrics)
      .def_property_readonly(
          "observations",
          [](py::object self) {
            auto& b = self.cast<Env&>().buffers();
            return View(b.observations.data(), {b.num_agents, 3, b.window, b.window}, self);
          })
      .def_property_readonly("rewards",
                             [](py::object self) {
                               auto& b = self.cast<Env&>().buffers();
                               return View(b.rewards.data(), {b.num_agents}, self);
                             })
      .def_property_readonly("terminated",
                             [](py::object self) {
                               auto& b = self.cast<Env&>().buffers();
                               return View(b.terminated.data(), {b.num_agents}, self);
                             })
      .def_property_readonly("truncated",
                             [](py::object self) {
                               auto& b = self.cast<Env&>().buffers();
                               return View(b.truncated.data(), {b.num_agents}, self);
                             })
      .def_property_readonly("active", [](py::object self) {
        auto& b = self.cast<Env&>().buffers();
        return View(b.active.data(), {b.num_agents}, self);
      });

  py::class_<BatchEnv>(m, "BatchEnv")
      .def(py::init<const std::vector<std::string>&, const py::dict&, int, int, int64_t, bool>(),
           py::arg("maps"), py::arg("options"), py::arg("num_envs"), py::arg("num_threads") = 1,
           py::arg("seed") = 0, py::arg("auto_reset") = true)
      .def("reset", [](BatchEnv& b) { b.pool().Reset(); })
      .def("step", &BatchEnv::Step)
      .def_property_readonly("num_envs", [](BatchEnv& b) { return b.pool().num_envs(); })
      .def_property_readonly("num_agents", [](BatchEnv& b) { return b.pool().num_agents(); })
      .def_property_readonly("observations",
                             [](py::object self) {
                               auto& p = self.cast<BatchEnv&>().pool();
                               return View(
                                   p.observations().data(),
                                   {p.num_envs(), p.num_agents(), 3, p.window(), p.window()}, self);
                             })
      .def_property_readonly(
          "rewards",
          [](py::object self) {
            auto& p = self.cast<BatchEnv&>().pool();
            return View(p.rewards().data(), {p.num_envs(), p.num_agents()}, self);
          })
      .def_property_readonly(
          "terminated",
          [](py::object self) {
            auto& p = self.cast<BatchEnv&>().pool();
            return View(p.terminated().data(), {p.num_envs(), p.num_agents()}, self);
          })
      .def_property_readonly(
          "truncated",
          [](py::object self) {
            auto& p = self.cast<BatchEnv&>().pool();
            return View(p.truncated().data(), {p.num_envs(), p.num_agents()}, self);
          })
      .def_property_readonly("active",
                             [](py::object self) {
                               auto& p = self.cast<BatchEnv&>().pool();
                               return View(p.active().data(), {p.num_envs(), p.num_agents()}, self);
                             })
      .def_property_readonly("episode_done",
                             [](py::object self) {
                               auto& p = self.cast<BatchEnv&>().pool();
                               return View(p.episode_done().data(), {p.num_envs()}, self);
                             })
      .def("last_metrics", [](BatchEnv& b) {
        py::list out;
        for (const auto& m : b.pool().last_metrics()) out.append(MetricsDict(m));
        return out;
      });

  py::class_<Baseline>(m, "Baseline")
      .def(py::init<const std::string&, uint64_t>(), py::arg("name"), py::arg("seed") = 0)
      .def("reset", &Baseline::Reset, py::arg("seed") = 0)
      .def("act", &Baseline::Act)
      .def("act_on_state", &Baseline::ActOnState, py::arg("map"), py::arg("positions"),
           py::arg("targets"), py::arg("active") = py::none(), py::arg("collision_system") = "soft",
           py::arg("obs_radius") = 5);

  py::class_<Srmt>(m, "Srmt")
      .def(py::init<const std::string&, bool, uint64_t, float, const std::string&>(),
           py::arg("checkpoint"), py::arg("greedy") = false, py::arg("seed") = 0,
           py::arg("temperature") = 1.0f, py::arg("path_planner") = "shortest")
      .def("env_options", &Srmt::EnvOptions)
      .def("begin_episode", &Srmt::BeginEpisode, py::arg("env"), py::arg("seed") = py::none())
      .def("act", &Srmt::Act);

  m.def("run_lmapf", &RunLmapf, py::arg("set"), py::arg("out"), py::arg("baseline") = "",
        py::arg("checkpoint") = "", py::arg("path_planner") = "shortest",
        py::arg("temperature") = 1.0f, py::arg("greedy") = false, py::arg("seed") = 0,
        py::arg("limit") = 0, py::arg("threads") = 2, py::arg("method") = "");

  // The project's one statistics module (env_server/eval/stats.hpp), for the Python summaries.
  py::module_ st = m.def_submodule("stats", "env_server/eval/stats.hpp: the tables' intervals");
  st.def("student_t95", &env::StudentT95, py::arg("dof"));
  st.def(
      "mean_ci95",
      [](const std::vector<double>& x) {
        const env::MeanCi m = env::MeanWithCi(x);
        return py::make_tuple(m.mean, m.n >= 2 ? py::object(py::float_(m.ci95)) : py::none());
      },
      py::arg("samples"));
  st.def(
      "paired_difference95",
      [](const std::vector<double>& a, const std::vector<double>& b) {
        if (a.size() != b.size()) throw py::value_error("paired_difference95: unequal lengths");
        const env::MeanCi m = env::PairedDifference(a, b);
        return py::make_tuple(m.mean, m.n >= 2 ? py::object(py::float_(m.ci95)) : py::none());
      },
      py::arg("a"), py::arg("b"));
  st.def(
      "wilson95",
      [](int k, int n) {
        const env::Interval i = env::Wilson95(k, n);
        return py::make_tuple(i.lo, i.hi);
      },
      py::arg("k"), py::arg("n"));
  st.def(
      "count_successes",
      [](const std::vector<double>& x, double threshold) {
        const env::SuccessCount c = env::CountSuccesses(x, threshold);
        return py::make_tuple(c.k, c.n, c.ci.lo, c.ci.hi);
      },
      py::arg("samples"), py::arg("threshold"));
  st.def(
      "bootstrap_mean95",
      [](const std::vector<double>& x, int resamples, uint64_t seed) {
        const env::MeanInterval m = env::BootstrapMean95(x, resamples, seed);
        return py::make_tuple(m.mean, m.ci.lo, m.ci.hi);
      },
      py::arg("samples"), py::arg("resamples") = 10000, py::arg("seed") = 20261225);
}
