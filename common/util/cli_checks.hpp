// CLI11 checks the commands share, so every budget, count and file flag refuses the same bad
// values with the same words (a 0, negative or NaN budget is not "no budget").
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace srmt::util {

namespace detail {
inline std::string FiniteAtLeast(const std::string& s, bool allow_zero) {
  double x = 0.0;
  try {
    size_t used = 0;
    x = std::stod(s, &used);
    if (used != s.size()) return "expected a number, got '" + s + "'";
  } catch (const std::exception&) {
    return "expected a number, got '" + s + "'";
  }
  if (!std::isfinite(x) || x < 0 || (x == 0 && !allow_zero)) {
    return std::string(allow_zero ? "must be a finite number >= 0"
                                  : "must be a finite number > 0") +
           ", got " + s;
  }
  return "";
}
}  // namespace detail

// A number > 0 and finite (a time budget: 0, negative or NaN is not "no budget").
inline const CLI::Validator kPositiveFinite(
    [](std::string& s) { return detail::FiniteAtLeast(s, false); }, "POSITIVE");
// A number >= 0 and finite (where 0 means "none", as the flag's help says).
inline const CLI::Validator kNonNegativeFinite(
    [](std::string& s) { return detail::FiniteAtLeast(s, true); }, "NON-NEGATIVE");

// A count in [1, hi].
inline CLI::Validator CountUpTo(long long hi) { return CLI::Range(1LL, hi); }

}  // namespace srmt::util

namespace srmt::util {

namespace detail {
inline size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}
}  // namespace detail

// Every command's CLI style, called before its options are declared: --help shows each
// option's default; errors as CLI11 prints them, plus "did you mean --x?" for every unexpected
// --flag close to a known one (edit distance <= max(2, length / 4)), or one the unexpected flag
// begins (--max-env-step for --max-env-steps).
inline void StandardCommandLine(CLI::App& app) {
  app.option_defaults()->always_capture_default();
  // An option whose text names where its default comes from ("default experiment.x", "default
  // $SRMT_DDS_PROFILES") keeps that text alone: its stored placeholder (0, "") means nothing.
  app.preparse_callback([&app](size_t) {
    std::function<void(CLI::App*)> clear = [&](CLI::App* x) {
      for (CLI::Option* o : x->get_options()) {
        if (o->get_description().find("(default") != std::string::npos ||
            o->get_description().find("default: ") != std::string::npos) {
          o->default_str("");
        }
      }
      for (CLI::App* sub : x->get_subcommands([](CLI::App*) { return true; })) clear(sub);
    };
    clear(&app);
  });
  app.failure_message([](const CLI::App* a, const CLI::Error& e) {
    const std::string msg = CLI::FailureMessage::simple(a, e);
    if (dynamic_cast<const CLI::ExtrasError*>(&e) == nullptr) return msg;
    std::string hints;
    std::vector<std::string> names;
    std::function<void(const CLI::App*)> collect = [&](const CLI::App* x) {
      for (const CLI::Option* o : x->get_options()) {
        for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
      }
      for (const CLI::App* sub :
           const_cast<CLI::App*>(x)->get_subcommands([](CLI::App*) { return true; })) {
        collect(sub);
      }
    };
    collect(a);
    for (const std::string& extra : a->remaining(true)) {
      if (extra.rfind("--", 0) != 0) continue;
      const std::string flag = extra.substr(0, extra.find('='));
      std::string best;
      size_t best_d = std::string::npos;
      for (const std::string& n : names) {
        const size_t d = n.rfind(flag, 0) == 0 ? 1 : detail::EditDistance(flag, n);
        if (d < best_d) best_d = d, best = n;
      }
      if (!best.empty() && best_d <= std::max<size_t>(2, flag.size() / 4)) {
        hints += "did you mean " + best + " (for " + flag + ")?\n";
      }
    }
    // The hints before CLI11's closing "Run with --help ..." line.
    const size_t run_with = msg.find("Run with ");
    return run_with == std::string::npos ? msg + hints
                                         : msg.substr(0, run_with) + hints + msg.substr(run_with);
  });
}

// The shape of every program's main: runs `body` (which parses `app` and does the work,
// returning the exit status); a bad command line ends as CLI11 ends it (its message, its code),
// any other exception as "<program>: error: <what>" on stderr and status 1.
inline int RunProgram(CLI::App& app, const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace srmt::util
