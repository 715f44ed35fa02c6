#include "magtensor/dds/shutdown.hpp"

#include <pthread.h>
#include <signal.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "magtensor/dds/log.hpp"

namespace magtensor::dds {
namespace {
std::mutex g_mutex;
std::condition_variable g_cv;
bool g_requested = false;
std::string g_reason;
}  // namespace

void Shutdown::install() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // inherited by every thread created later
  std::thread([set]() {
    int sig = 0;
    while (sigwait(&set, &sig) == 0) {
      request(sig == SIGINT ? "SIGINT" : "SIGTERM");
    }
  }).detach();
}

bool Shutdown::requested() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_requested;
}

void Shutdown::request(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (g_requested) return;
    g_requested = true;
    g_reason = why;
  }
  infoLog("shutdown_requested").kv("reason", why);
  g_cv.notify_all();
}

bool Shutdown::waitFor(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(g_mutex);
  return g_cv.wait_for(lock, timeout, [] { return g_requested; });
}

bool Shutdown::waitUntil(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock<std::mutex> lock(g_mutex);
  return g_cv.wait_until(lock, deadline, [] { return g_requested; });
}

std::string Shutdown::reason() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_reason;
}

}  // namespace magtensor::dds
