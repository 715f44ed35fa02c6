#pragma once
// What every magtensor process main() does around its node: signal handling first (before
// any DDS thread exists), one error log line and a non-zero exit code on failure.
#include <functional>

namespace magtensor::dds {

// Exit codes: 0 ok, 1 runtime failure, 2 configuration / command-line error.
int runProcess(const char* component_type, const std::function<int()>& body);

}  // namespace magtensor::dds
