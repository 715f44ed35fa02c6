#pragma once
// Hand-off from DDS listener threads to the component's own thread: listeners push, the main
// loop pops with a timeout (so it can also watch the shutdown flag and publish status).
// Bounded: a component that falls behind its input drops the oldest droppable item (a sample;
// never a calibration or a request: `droppable` says which), counts the drop in the
// participant's events (queue_dropped) and logs it once per episode. Components size it by
// their sample reader's history depth, i.e. the same seconds of data as the QoS profile
// (deploy/qos/magtensor.xml), so memory is flat on an unbounded stream.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "magtensor/dds/events.hpp"

namespace magtensor::dds {

template <class T>
class BoundedQueue {
 public:
  BoundedQueue(std::string name, std::size_t capacity, EventCounters& counters,
               std::function<bool(const T&)> droppable = {})
      : capacity_(capacity < 1 ? 1 : capacity),
        droppable_(std::move(droppable)),
        counters_(counters),
        episode_(QosEvent::QueueDropped, std::move(name), std::chrono::seconds(1)) {}

  void push(T v) {
    bool dropped = false;
    {
      std::lock_guard<std::mutex> lock(m_);
      if (q_.size() >= capacity_) dropped = dropOldest();
      q_.push_back(std::move(v));
    }
    if (dropped)
      episode_.event(counters_, 1, {{"capacity", std::to_string(capacity_)}});
    cv_.notify_one();
  }
  std::optional<T> popFor(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_for(lock, timeout, [this] { return !q_.empty(); })) return std::nullopt;
    T v = std::move(q_.front());
    q_.pop_front();
    return v;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(m_);
    return q_.size();
  }
  std::size_t capacity() const { return capacity_; }

 private:
  // Called with the lock held and the queue full. Items that may not be dropped are rare
  // (calibrations, requests), so the first droppable one is found near the front.
  bool dropOldest() {
    for (auto it = q_.begin(); it != q_.end(); ++it)
      if (!droppable_ || droppable_(*it)) {
        q_.erase(it);
        return true;
      }
    return false;  // nothing droppable: the queue grows past capacity by non-droppable items only
  }
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<T> q_;
  std::size_t capacity_;
  std::function<bool(const T&)> droppable_;
  EventCounters& counters_;
  Episode episode_;
};

}  // namespace magtensor::dds
