// libFuzzer: the CSV/stream line parser and the line splitter of LineSource (via a pipe-free
// path: parseSampleLine on every piece, as LineSource hands them over).
#include <cstdint>
#include <string>

#include "acquisition.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find_first_of("\r\n", start);
    if (end == std::string::npos) end = text.size();
    auto r = magtensor::parseSampleLine(text.substr(start, end - start), "fuzz:1");
    if (r && std::holds_alternative<magtensor::RawSample>(*r)) {
      const auto& s = std::get<magtensor::RawSample>(*r);
      if (magtensor::checkSampleRange(s, {})) __builtin_trap();  // the parser applies the range check
    }
    start = end + 1;
  }
  return 0;
}
