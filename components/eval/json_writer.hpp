#pragma once
// Minimal streaming JSON writer: enough for the evaluator's report, no dependency.
#include <ostream>
#include <string>
#include <vector>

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
  void separate();
  std::ostream& out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
  std::size_t non_finite_ = 0, infinite_ = 0;
};

std::string jsonEscape(const std::string& s);

}  // namespace magtensor
