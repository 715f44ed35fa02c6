#pragma once
// The supervisor behind magtensor-launch: starts a host manifest's components in order,
// restarts one that fails (exponential back-off, at most `limit` restarts within `window_s`,
// every decision logged), stops them in reverse order on SIGINT/SIGTERM (SIGTERM, then SIGKILL
// after stop_timeout_ms), and gives up — stopping the rest, exit code 1 — when a component
// cannot be kept up. A component that exits 0 is done (restart="on-failure", the default) and
// is not restarted; when every component is done the supervisor exits 0.
#include <sys/types.h>

#include <chrono>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "manifest.hpp"

namespace magtensor::launch {

class Supervisor {
 public:
  explicit Supervisor(HostManifest manifest);
  // Blocks SIGINT/SIGTERM/SIGCHLD for the calling thread (call before any other thread).
  static void blockSignals();
  // Runs until stopped or given up; returns the process exit code (0 or 1).
  int run();

 private:
  using Clock = std::chrono::steady_clock;
  struct Child {
    const ManifestComponent* spec = nullptr;
    pid_t pid = -1;
    bool done = false;  // exited for good (clean exit, or restart="never")
    int consecutive_failures = 0;
    std::deque<Clock::time_point> restarts;  // within the window
    Clock::time_point started{}, restart_at{};
    bool pending_restart = false;
  };
  bool start(Child& c);
  void onExit(Child& c, int status);
  void stopAll();
  HostManifest m_;
  std::vector<Child> children_;
  bool gave_up_ = false;
};

// Stale Fast DDS shared memory: `fastdds shm clean` at the supervisor's start, after a component
// died (signal or exit ≠ 0) and after a stop that needed SIGKILL; logged as `shm_cleaned` with
// the counts, or `shm_clean_failed` (e.g. fastdds-tools missing), never fatal.
void cleanStaleSharedMemory(const std::string& host, const std::string& reason);
struct ShmCleanResult {
  int zombie_ports = 0, zombie_segments = 0;
};
// The counts in `fastdds shm clean`'s output; nullopt if it is not that output.
std::optional<ShmCleanResult> parseShmClean(const std::string& output);

// "exit 3" / "signal 9 (Killed)".
std::string describeStatus(int wait_status);

}  // namespace magtensor::launch
