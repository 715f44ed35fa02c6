#include "magtensor/dds/calibration_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include "calibrationPubSubTypes.h"
#include "magtensor/dds/safe_file.hpp"

namespace magtensor::dds {

namespace {

std::uint64_t fnv1a(const unsigned char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  return h;
}

}  // namespace

void saveCalibrationFile(const std::string& path, const msg::Calibration& c) {
  msg::CalibrationPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<msg::Calibration*>(&c))());
  if (!type.serialize(const_cast<msg::Calibration*>(&c), &payload))
    throw std::runtime_error("calibration file '" + path + "': cannot serialise the calibration");
  char header[96];
  const int hn = std::snprintf(header, sizeof header, "magtensor-calibration 1 %u %016llx\n", payload.length,
                               static_cast<unsigned long long>(fnv1a(payload.data, payload.length)));
  std::string bytes(header, static_cast<std::size_t>(hn));
  bytes.append(reinterpret_cast<const char*>(payload.data), payload.length);
  try {
    writeFileAtomically(path, bytes);  // temp + fsync + rename + dir fsync; never through a symlink
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("calibration ") + e.what());
  }
}

std::optional<std::variant<msg::Calibration, std::string>> loadCalibrationFile(const std::string& path) {
  using Result = std::variant<msg::Calibration, std::string>;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return std::nullopt;
    return Result(std::string("cannot open '") + path + "': " + std::strerror(errno));
  }
  std::vector<unsigned char> bytes;
  unsigned char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.insert(bytes.end(), buf, buf + n);
    if (bytes.size() > kMaxCalibrationFileBytes) {
      ::close(fd);
      return Result("'" + path + "' is larger than " + std::to_string(kMaxCalibrationFileBytes) + " bytes");
    }
  }
  ::close(fd);
  auto nl = std::find(bytes.begin(), bytes.end(), '\n');
  if (nl == bytes.end()) return Result("'" + path + "': no header line (torn or not a calibration file)");
  const std::string header(bytes.begin(), nl);
  unsigned length = 0;
  unsigned long long sum = 0;
  char tail = 0;
  if (std::sscanf(header.c_str(), "magtensor-calibration 1 %u %16llx%c", &length, &sum, &tail) != 2)
    return Result("'" + path + "': header '" + header.substr(0, 80) + "' is not 'magtensor-calibration 1 <bytes> <checksum>'");
  const std::size_t offset = static_cast<std::size_t>(nl - bytes.begin()) + 1;
  if (bytes.size() - offset != length)
    return Result("'" + path + "': " + std::to_string(bytes.size() - offset) + " payload bytes, header says " +
                  std::to_string(length) + " (torn write?)");
  if (fnv1a(bytes.data() + offset, length) != sum) return Result("'" + path + "': checksum mismatch (corrupt file)");
  msg::CalibrationPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(length);
  std::memcpy(payload.data, bytes.data() + offset, length);
  payload.length = length;
  msg::Calibration c;
  try {
    if (!type.deserialize(&payload, &c)) return Result("'" + path + "': payload does not decode as a calibration");
  } catch (const std::exception& e) {
    return Result("'" + path + "': payload does not decode: " + e.what());
  }
  return Result(std::move(c));
}

}  // namespace magtensor::dds
