#pragma once
// Streaming-style JSON writer for the evaluator's report, built on nlohmann-json: the calls
// build an ordered nlohmann::json document (keys in the order written), which is printed
// when the outermost object or array is closed. Doubles keep the report's 9 significant
// digits; non-finite numbers become null.
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace magtensor {

class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& out) : out_(out) {}
  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(const std::string& k);
  JsonWriter& value(const std::string& v);
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  JsonWriter& value(double v);  // non-finite numbers become null
  JsonWriter& value(long long v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(std::size_t v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& null();
  std::size_t nonFinite() const { return non_finite_; }  // doubles written as null so far
  std::size_t infinite() const { return infinite_; }     // of which ±inf
  template <typename T>
  JsonWriter& field(const std::string& k, const T& v) {
    key(k);
    return value(v);
  }

 private:
  nlohmann::ordered_json* add(nlohmann::ordered_json v);  // into the open container
  void close();
  std::ostream& out_;
  nlohmann::ordered_json root_;
  std::vector<nlohmann::ordered_json*> open_;  // containers being written
  std::string key_;
  bool have_key_ = false;
  std::size_t non_finite_ = 0, infinite_ = 0;
};

}  // namespace magtensor
