// A child process for integration tests: spawned with posix_spawn, output captured to a file,
// every wait bounded, killed on destruction if still running.
#pragma once

#include <sys/types.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace srmt::testing {

// True once `f()` is, polled every `every` for at most `timeout` (then one last try).
template <class F>
bool Eventually(F f, std::chrono::milliseconds timeout,
                std::chrono::milliseconds every = std::chrono::milliseconds(200)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(every);
  }
  return f();
}

// A DDS domain for this test process, 1..230: the process id shifted by a per-test `offset`
// keeps tests that run at once (ctest -j) apart.
inline int TestDomain(int offset) { return 1 + static_cast<int>((getpid() + offset) % 230); }

class ChildProcess {
 public:
  // Runs `argv[0]` with `argv`; stdout and stderr go to `output_file`. Throws on failure.
  // `own_process_group`: the child leads a process group of its own, and the destructor kills
  // what is left of that group (the processes the child started, e.g. chromedriver's browser).
  ChildProcess(std::vector<std::string> argv, std::string output_file,
               bool own_process_group = false);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // The exit status, or nullopt if it still ran after `timeout` (it is then killed).
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  // True while the child runs; once it has exited, its status is kept for Wait.
  bool Running();
  // Sends SIGTERM (the peers stop at once and exit cleanly).
  void Terminate();
  // Sends SIGKILL (a crash: no clean shutdown) and reaps the child.
  void Kill();
  // Sends `signal` (e.g. SIGSTOP, SIGCONT) if the child still runs.
  void Signal(int signal);
  std::string Output() const;
  pid_t pid() const { return pid_; }
  // True once the output has a line containing `text`, polled for at most `timeout`.
  bool WaitForOutput(const std::string& text, std::chrono::milliseconds timeout) const;
  // key=value pairs of the output's last line that contains `key=` ("" when none).
  std::string Value(const std::string& key) const;

 private:
  pid_t pid_ = -1;
  std::string output_file_;
  std::optional<int> status_;
  bool own_process_group_ = false;
};

}  // namespace srmt::testing
