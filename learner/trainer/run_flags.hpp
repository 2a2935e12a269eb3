// A training command's share of its run folder (srmt_train, srmt_learner): the flags a run keeps
// in <run_dir>/options.json, so that --resume continues with them unless they are given again.
// Header-only: the commands link CLI11, the learner library does not.
#pragma once

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace srmt::learner {

// Parses `args` (argv without the program name, in order).
inline void ParseArgs(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  app.parse(args);
}

// Parses the command line and returns it without the program name (for ParseWithStoredFlags);
// the program's name goes to `app` for its usage line, as CLI11's own parse(argc, argv) does.
inline std::vector<std::string> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  app.name(argv[0]);
  std::vector<std::string> args(argv + 1, argv + argc);
  ParseArgs(app, args);
  return args;
}

// {"--flag": "value"} of the `kept` flags given on app's last parse ("" for a switch).
inline nlohmann::json GivenFlags(const CLI::App& app, std::span<const std::string> kept) {
  nlohmann::json given = nlohmann::json::object();
  for (const std::string& name : kept) {
    const CLI::Option* opt = app.get_option(name);
    if (opt->count() == 0) continue;
    given[name] = opt->get_expected_max() == 0 ? std::string() : opt->results().back();
  }
  return given;
}

// A resumed run: parses `args` again with the run's `stored` flags (ReadCommandFlags) that are
// kept and were not given now, and prints them ("the run's own flags: ..."). Returns the flags
// in force (GivenFlags after the merge). Throws std::runtime_error naming `source` when a stored
// value no longer parses.
inline nlohmann::json ParseWithStoredFlags(CLI::App& app, const std::vector<std::string>& args,
                                           const nlohmann::json& stored,
                                           std::span<const std::string> kept,
                                           const std::string& source, std::ostream& os) {
  nlohmann::json given = GivenFlags(app, kept);
  if (!stored.is_object()) return given;
  std::vector<std::string> merged = args, taken;
  for (const auto& [name, value] : stored.items()) {
    if (std::find(kept.begin(), kept.end(), name) == kept.end() || given.contains(name) ||
        !value.is_string()) {
      continue;
    }
    const std::string v = value.get<std::string>();
    merged.push_back(name);
    if (!v.empty()) merged.push_back(v);
    taken.push_back(v.empty() ? name : name + " " + v);
  }
  if (taken.empty()) return given;
  app.clear();
  try {
    ParseArgs(app, merged);
  } catch (const CLI::ParseError& e) {
    throw std::runtime_error(fmt::format("{}: {}", source, e.what()));
  }
  os << "the run's own flags: " << fmt::format("{}", fmt::join(taken, " ")) << "\n";
  return GivenFlags(app, kept);
}

}  // namespace srmt::learner
