#include "json_writer.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace magtensor {
using nlohmann::ordered_json;

ordered_json* JsonWriter::add(ordered_json v) {
  if (open_.empty()) {
    root_ = std::move(v);
    return &root_;
  }
  ordered_json& c = *open_.back();
  if (c.is_object()) {
    if (!have_key_) throw std::logic_error("JsonWriter: value in an object without a key");
    have_key_ = false;
    c[key_] = std::move(v);
    return &c[key_];
  }
  c.push_back(std::move(v));
  return &c.back();
}

void JsonWriter::close() {
  if (open_.empty()) throw std::logic_error("JsonWriter: close without an open container");
  open_.pop_back();
  // The document is complete; invalid UTF-8 (never expected) is replaced rather than thrown.
  if (open_.empty()) out_ << root_.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

JsonWriter& JsonWriter::beginObject() {
  open_.push_back(add(ordered_json::object()));
  return *this;
}
JsonWriter& JsonWriter::endObject() {
  close();
  return *this;
}
JsonWriter& JsonWriter::beginArray() {
  open_.push_back(add(ordered_json::array()));
  return *this;
}
JsonWriter& JsonWriter::endArray() {
  close();
  return *this;
}
JsonWriter& JsonWriter::key(const std::string& k) {
  key_ = k;
  have_key_ = true;
  return *this;
}
JsonWriter& JsonWriter::value(const std::string& v) {
  add(v);
  return *this;
}
JsonWriter& JsonWriter::value(double v) {
  if (!std::isfinite(v)) {
    ++non_finite_;
    if (std::isinf(v)) ++infinite_;
    return null();
  }
  // The report's precision (9 significant digits): the printed number is the shortest text of
  // the rounded double, the same value the former hand-written output had.
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  add(std::strtod(buf, nullptr));
  return *this;
}
JsonWriter& JsonWriter::value(long long v) {
  add(v);
  return *this;
}
JsonWriter& JsonWriter::value(bool v) {
  add(v);
  return *this;
}
JsonWriter& JsonWriter::null() {
  add(nullptr);
  return *this;
}

}  // namespace magtensor
