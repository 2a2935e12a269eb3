// srmt_env_client: asks a running srmt_env_server (by its --name) for its metrics (JSON), an
// episode's rendering (SVG), or a reset of one environment's running episode.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "common/transport/decentralised_channel.hpp"
#include "common/util/cli_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"srmt_env_client: metrics, render and reset requests to an env server over DDS"};
  srmt::util::StandardCommandLine(app);
  std::string server = "env-server", profiles, out;
  int domain = 0, timeout_s = 10;
  srmt::transport::ServerRequestMessage q;
  app.add_option("--env-server", server, "the server's --name");
  app.add_option("--domain", domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--profile,--profiles", profiles,
                 "Fast DDS XML profiles (deploy/profiles/local.xml; default $SRMT_DDS_PROFILES)");
  app.add_option("request", q.kind, "metrics | render | reset")
      ->required()
      ->check(CLI::IsMember({"metrics", "render", "reset"}));
  app.add_option("--env-id", q.env_id, "reset: which environment")->check(CLI::NonNegativeNumber);
  app.add_option("--episode", q.episode, "render: episode index in the server's log (-1: newest)");
  app.add_option("--out", out, "write the reply's body here (default: standard output)");
  app.add_option("--timeout-s", timeout_s, "give up after this long")->check(CLI::PositiveNumber);
  return srmt::util::RunProgram(app, "srmt_env_client", [&] {
    app.parse(argc, argv);
    srmt::transport::Participant participant(srmt::transport::DecentralisedParticipant(
        profiles, domain, fmt::format("env-client-{}", ::getpid())));
    srmt::transport::EnvServerClient client(participant, server,
                                            fmt::format("env-client-{}", ::getpid()));
    const auto reply = client.Ask(q, std::chrono::seconds(timeout_s));
    if (!reply) {
      fmt::print(stderr,
                 "srmt_env_client: no reply from env server '{}' on domain {} within {} s\n",
                 server, domain, timeout_s);
      return 1;
    }
    if (!reply->ok) {
      fmt::print(stderr, "srmt_env_client: the server refused: {}\n", reply->error);
      return 1;
    }
    if (out.empty()) {
      std::cout << reply->body << "\n";
    } else {
      std::ofstream f(out);
      if (!f) throw std::runtime_error(fmt::format("cannot write '{}'", out));
      f << reply->body;
    }
    return 0;
  });
}
