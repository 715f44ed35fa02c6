#include "supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <regex>

#include "magtensor/dds/log.hpp"

namespace magtensor::launch {

using dds::errorLog;
using dds::infoLog;
using dds::warnLog;

namespace {
sigset_t handledSignals() {
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, SIGINT);
  sigaddset(&s, SIGTERM);
  sigaddset(&s, SIGCHLD);
  return s;
}
std::string joined(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) out += (out.empty() ? "" : " ") + a;
  return out;
}
}  // namespace

std::optional<ShmCleanResult> parseShmClean(const std::string& output) {
  std::smatch ports, segments;
  if (!std::regex_search(output, ports, std::regex(R"((\d+) zombie ports cleaned)")) ||
      !std::regex_search(output, segments, std::regex(R"((\d+) zombie segments cleaned)")))
    return std::nullopt;
  return ShmCleanResult{std::stoi(ports[1]), std::stoi(segments[1])};
}

void cleanStaleSharedMemory(const std::string& host, const std::string& reason) {
  // `fastdds shm clean` (fastdds-tools): removes segments and ports whose lock no live process
  // holds, so running it beside live components is safe. Bounded in time: a supervisor never
  // hangs on it.
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) {
    warnLog("shm_clean_failed").kv("host", host).kv("reason", reason).kv("error", std::strerror(errno));
    return;
  }
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    sigset_t s = handledSignals();
    sigprocmask(SIG_UNBLOCK, &s, nullptr);
    execlp("fastdds", "fastdds", "shm", "clean", static_cast<char*>(nullptr));
    std::fprintf(stderr, "cannot run fastdds (package fastdds-tools): %s\n", std::strerror(errno));
    _exit(127);
  }
  close(out[1]);
  if (pid < 0) {
    close(out[0]);
    warnLog("shm_clean_failed").kv("host", host).kv("reason", reason).kv("error", std::strerror(errno));
    return;
  }
  std::string text;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool timed_out = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{out[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    char buf[512];
    const ssize_t n = read(out[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (text.size() < 4096) text.append(buf, static_cast<std::size_t>(n));
  }
  close(out[0]);
  if (timed_out) kill(pid, SIGKILL);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  const auto r = parseShmClean(text);
  if (timed_out || !WIFEXITED(st) || WEXITSTATUS(st) != 0 || !r) {
    for (auto& ch : text)
      if (ch == '\n') ch = ' ';
    warnLog("shm_clean_failed").kv("host", host).kv("reason", reason)
        .kv("status", timed_out ? std::string("no exit within 30 s") : describeStatus(st)).kv("output", text);
    return;
  }
  infoLog("shm_cleaned").kv("host", host).kv("reason", reason).kv("zombie_segments", r->zombie_segments)
      .kv("zombie_ports", r->zombie_ports);
}

std::string describeStatus(int st) {
  if (WIFEXITED(st)) return "exit " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return "signal " + std::to_string(WTERMSIG(st)) + " (" + strsignal(WTERMSIG(st)) + ")";
  return "status " + std::to_string(st);
}

Supervisor::Supervisor(HostManifest manifest) : m_(std::move(manifest)) {
  children_.resize(m_.components.size());
  for (std::size_t i = 0; i < children_.size(); ++i) children_[i].spec = &m_.components[i];
}

void Supervisor::blockSignals() {
  sigset_t s = handledSignals();
  sigprocmask(SIG_BLOCK, &s, nullptr);
}

bool Supervisor::start(Child& c) {
  const auto argv = m_.commandLine(*c.spec);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    errorLog("component_start_failed").kv("name", c.spec->name).kv("host", m_.host).kv("error", std::strerror(errno));
    return false;
  }
  if (pid == 0) {
    // Own process group: a terminal's Ctrl-C reaches the supervisor only, which stops the
    // components in order. If the supervisor dies, the component gets SIGTERM.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    sigset_t s = handledSignals();
    sigprocmask(SIG_UNBLOCK, &s, nullptr);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "magtensor-launch: cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  c.pid = pid;
  c.started = Clock::now();
  c.pending_restart = false;
  infoLog("component_started").kv("name", c.spec->name).kv("host", m_.host).kv("pid", pid)
      .kv("command", joined(argv));
  return true;
}

void Supervisor::onExit(Child& c, int st) {
  const auto now = Clock::now();
  const auto ran_ms = std::chrono::duration_cast<std::chrono::milliseconds>(now - c.started).count();
  const pid_t pid = c.pid;
  c.pid = -1;
  const bool clean = WIFEXITED(st) && WEXITSTATUS(st) == 0;
  // A component that died (signal, or exit ≠ 0) may leave its Fast DDS shared memory behind.
  if (!clean) cleanStaleSharedMemory(m_.host, c.spec->name + " " + describeStatus(st));
  if (c.spec->restart == "never" || (clean && c.spec->restart == "on-failure")) {
    c.done = true;
    (clean ? infoLog("component_exited") : warnLog("component_exited"))
        .kv("name", c.spec->name).kv("host", m_.host).kv("pid", pid).kv("status", describeStatus(st))
        .kv("ran_ms", ran_ms).kv("restart", "no");
    if (!clean) gave_up_ = true;  // restart="never" and it failed: the host is not complete
    return;
  }
  // A component that ran for a whole window is healthy again: back-off starts over.
  if (ran_ms > m_.restart.window_s * 1000LL) c.consecutive_failures = 0;
  while (!c.restarts.empty() && now - c.restarts.front() > std::chrono::seconds(m_.restart.window_s))
    c.restarts.pop_front();
  if (static_cast<int>(c.restarts.size()) >= m_.restart.limit) {
    errorLog("component_failed").kv("name", c.spec->name).kv("host", m_.host).kv("pid", pid)
        .kv("status", describeStatus(st)).kv("restarts", c.restarts.size()).kv("window_s", m_.restart.window_s)
        .kv("action", "giving up");
    gave_up_ = true;
    return;
  }
  long delay = m_.restart.backoff_ms;
  for (int i = 0; i < c.consecutive_failures && delay < m_.restart.backoff_max_ms; ++i) delay *= 2;
  if (delay > m_.restart.backoff_max_ms) delay = m_.restart.backoff_max_ms;
  ++c.consecutive_failures;
  c.restarts.push_back(now);
  c.pending_restart = true;
  c.restart_at = now + std::chrono::milliseconds(delay);
  warnLog("component_died").kv("name", c.spec->name).kv("host", m_.host).kv("pid", pid)
      .kv("status", describeStatus(st)).kv("ran_ms", ran_ms).kv("restart_in_ms", delay)
      .kv("restart", c.restarts.size()).kv("limit", m_.restart.limit);
}

void Supervisor::stopAll() {
  bool killed = false;
  // Reverse start order: consumers before their sources, the discovery server last.
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    Child& c = *it;
    c.pending_restart = false;
    if (c.pid <= 0) continue;
    infoLog("component_stopping").kv("name", c.spec->name).kv("host", m_.host).kv("pid", c.pid);
    kill(c.pid, SIGTERM);
    const auto deadline = Clock::now() + std::chrono::milliseconds(m_.restart.stop_timeout_ms);
    int st = 0;
    pid_t r = 0;
    while ((r = waitpid(c.pid, &st, WNOHANG)) == 0 && Clock::now() < deadline) usleep(20000);
    if (r == 0) {
      warnLog("component_kill").kv("name", c.spec->name).kv("host", m_.host).kv("pid", c.pid)
          .kv("reason", "no exit " + std::to_string(m_.restart.stop_timeout_ms) + " ms after SIGTERM");
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &st, 0);
      killed = true;
    }
    infoLog("component_stopped").kv("name", c.spec->name).kv("host", m_.host).kv("pid", c.pid)
        .kv("status", describeStatus(st));
    c.pid = -1;
  }
  if (killed) cleanStaleSharedMemory(m_.host, "components killed at stop");
}

int Supervisor::run() {
  infoLog("host_starting").kv("host", m_.host).kv("manifest", m_.file).kv("components", children_.size())
      .kv("discovery", m_.discovery.mode);
  cleanStaleSharedMemory(m_.host, "start");  // what earlier runs killed left in /dev/shm
  for (auto& c : children_)
    if (!start(c)) gave_up_ = true;
  const sigset_t sigs = handledSignals();
  bool stop_requested = false;
  while (!gave_up_) {
    timespec timeout{0, 50 * 1000 * 1000};
    const int sig = sigtimedwait(&sigs, nullptr, &timeout);
    if (sig == SIGINT || sig == SIGTERM) {
      infoLog("host_stopping").kv("host", m_.host).kv("signal", strsignal(sig));
      stop_requested = true;
      break;
    }
    int st = 0;
    pid_t pid;
    while ((pid = waitpid(-1, &st, WNOHANG)) > 0)
      for (auto& c : children_)
        if (c.pid == pid) onExit(c, st);
    const auto now = Clock::now();
    for (auto& c : children_)
      if (c.pending_restart && now >= c.restart_at && !gave_up_) {
        infoLog("component_restarting").kv("name", c.spec->name).kv("host", m_.host).kv("restart", c.restarts.size());
        if (!start(c)) gave_up_ = true;
      }
    bool all_done = true;
    for (const auto& c : children_) all_done = all_done && c.done;
    if (all_done) {
      infoLog("host_done").kv("host", m_.host).kv("reason", "every component exited cleanly");
      return 0;
    }
  }
  stopAll();
  if (gave_up_ && !stop_requested) {
    errorLog("host_failed").kv("host", m_.host).kv("reason", "a component could not be kept up");
    return 1;
  }
  infoLog("host_stopped").kv("host", m_.host);
  return 0;
}

}  // namespace magtensor::launch
