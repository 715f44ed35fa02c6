#include "magtensor/dds/refusals.hpp"

#include <sstream>

namespace magtensor::dds {

std::string OutOfScale::describe() const {
  std::ostringstream o;
  o.precision(6);
  o << field << " = " << value << " outside [" << min << ", " << max << "]";
  return o.str();
}

bool RefusalEpisodes::refuse(std::uint64_t stream) { return ++open_[stream] == 1; }

std::size_t RefusalEpisodes::accept(std::uint64_t stream) {
  if (open_.empty()) return 0;  // the common case: nothing refused, no lookup
  const auto it = open_.find(stream);
  if (it == open_.end()) return 0;
  const std::size_t n = it->second;
  open_.erase(it);
  return n;
}

}  // namespace magtensor::dds
