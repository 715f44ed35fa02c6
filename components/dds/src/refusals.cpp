#include "magtensor/dds/refusals.hpp"

#include <sstream>

namespace magtensor::dds {

std::string OutOfScale::describe() const {
  std::ostringstream o;
  o.precision(6);
  o << field << " = " << value << " outside [" << min << ", " << max << "]";
  return o.str();
}

bool RefusalEpisodes::refuse(std::uint64_t stream) {
  Episode& e = open_[stream];
  e.interleaved += e.quiet;  // the valid items since the last refusal were inside the episode
  e.quiet = 0;
  return ++e.refused == 1;
}

std::optional<RefusalEpisodes::Episode> RefusalEpisodes::accept(std::uint64_t stream) {
  if (open_.empty()) return std::nullopt;  // the common case: nothing refused, no lookup
  const auto it = open_.find(stream);
  if (it == open_.end() || ++it->second.quiet < quiet_run_) return std::nullopt;
  const Episode e = it->second;
  open_.erase(it);
  return e;
}

}  // namespace magtensor::dds
