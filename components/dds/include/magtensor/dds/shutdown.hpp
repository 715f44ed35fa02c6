#pragma once
// SIGINT/SIGTERM handling without async-signal-unsafe work: the signals are blocked in every
// thread (install() must run before the DDS participant starts its threads) and one thread
// waits for them with sigwait(), then wakes whoever waits on the stop condition.
#include <chrono>
#include <string>

namespace magtensor::dds {

class Shutdown {
 public:
  static void install();                 // call first thing in main()
  static bool requested();
  static void request(const std::string& why);  // a component may stop itself (source exhausted)
  // Waits up to `timeout`; returns true when a stop has been requested.
  static bool waitFor(std::chrono::milliseconds timeout);
  // Waits until an absolute time (steady clock, nanosecond resolution: the pacing of a
  // real-time source); returns true when a stop has been requested.
  static bool waitUntil(std::chrono::steady_clock::time_point deadline);
  static std::string reason();
};

}  // namespace magtensor::dds
