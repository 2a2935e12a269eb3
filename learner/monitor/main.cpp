// srmt_monitor: a live, read-only view of a fleet over DDS (status and metrics topics):
// throughput, losses, KL, lr, policy lag, episodes and a row per worker with its liveliness;
// with --http the same, live, as a web page.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "common/util/cli_checks.hpp"
#include "common/util/stop_signal.hpp"
#include "learner/monitor/monitor.hpp"

int main(int argc, char** argv) {
  CLI::App app{"SRMT monitor: joins a fleet's DDS domain read-only and shows the run live"};
  srmt::util::StandardCommandLine(app);
  srmt::monitor::MonitorOptions o;
  app.add_option("--domain", o.domain_id, "DDS domain id of the experiment (0..232)");
  app.add_option("--profile", o.profiles_file,
                 "Fast DDS XML profiles (deploy/profiles/local.xml; default $SRMT_DDS_PROFILES)");
  app.add_option("--experiment", o.experiment, "only this experiment (default: all in the domain)");
  app.add_option("--jsonl", o.jsonl_file, "record every status/metrics/liveliness sample here");
  app.add_option("--plot", o.plot_dir, "write learning-curve SVGs into this folder at the end");
  CLI::Option* once =
      app.add_flag("--once", o.once, "print one snapshot (after --once-wait seconds) and exit");
  app.add_option("--once-wait", o.once_wait_s, "seconds --once listens before printing");
  app.add_flag("--json", o.json, "snapshots as JSON lines instead of the text view");
  app.add_option("--refresh", o.refresh_s, "seconds between views (default 1)");
  app.add_option("--stale-after", o.stale_after_s,
                 "seconds without a heartbeat after which a process counts as dead (default 1.5)");
  app.add_option("--duration", o.duration_s, "exit after this many seconds (default: never)");
  app.add_flag("--until-finished", o.until_finished, "exit when the learner reports finished");
  app.add_option("--dds-statistics", o.dds_statistics,
                 "publish Fast DDS statistics topics from the monitor's participant: all, or a "
                 ";-separated list (default none)");
  app.add_option("--http", o.http_port,
                 "serve a live dashboard (learning curves, throughput, KL, lr, workers) on this "
                 "port; 0 picks a free one; the address is printed (default: none)")
      ->check(CLI::Range(0, 65535))
      ->excludes(once);
  app.add_option("--http-bind", o.http_bind,
                 "address the dashboard listens on; 0.0.0.0 serves other machines too")
      ->needs("--http");
  CLI11_PARSE(app, argc, argv);
  o.clear_screen = !o.once && !o.json && isatty(STDOUT_FILENO);
  // SIGINT/SIGTERM: the first stops the run as a budget does; a repeat 2 s or more later kills.
  std::atomic<bool>& stop = srmt::util::InstallStopSignals();
  std::signal(SIGPIPE, SIG_IGN);
  o.out = &std::cout;
  o.notes = &std::cerr;
  o.stop = &stop;
  try {
    const auto r = srmt::monitor::RunMonitor(o);
    if (!o.plot_dir.empty()) {
      std::cerr << "monitor: " << r.plots_written << " plot(s) in " << o.plot_dir << " ("
                << r.curve_points << " updates)\n";
    }
    if (r.processes_seen == 0) {
      // Exit status 2: nothing was heard (scripts test it); say why it may be.
      std::fprintf(stderr,
                   "srmt_monitor: no fleet process heard on DDS domain %d (is a fleet running on "
                   "this domain, with the same --profile? %s)\n",
                   o.domain_id, o.once ? "--once-wait gives discovery more time" : "");
      return 2;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "srmt_monitor: %s\n", e.what());
    return 1;
  }
}
