#pragma once
// A value or the reason there is none (C++17 has no std::expected). Estimators return this so
// a refused case ("no estimate: ...") is never mistaken for a position.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace magtensor {

template <class T>
class Result {
 public:
  static Result ok(T value) { return Result(std::move(value), {}); }
  static Result refused(std::string reason) { return Result(std::nullopt, std::move(reason)); }

  bool has_value() const { return value_.has_value(); }
  explicit operator bool() const { return has_value(); }
  // Throws std::logic_error carrying the reason when there is no value.
  const T& value() const {
    if (!value_) throw std::logic_error("no estimate: " + reason_);
    return *value_;
  }
  const T& operator*() const { return value(); }
  const T* operator->() const { return &value(); }
  // Why there is no value; empty when there is one.
  const std::string& reason() const { return reason_; }

 private:
  Result(std::optional<T> v, std::string reason) : value_(std::move(v)), reason_(std::move(reason)) {}
  std::optional<T> value_;
  std::string reason_;
};

}  // namespace magtensor
