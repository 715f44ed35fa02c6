// Buffers that grow with input have bounds (issue 10): the identifier's segments.
#include <gtest/gtest.h>

#include "identification.hpp"

namespace magtensor {
namespace {

TEST(BoundedBuffers, IdentifierSegmentsKeepTheMostRecentSamples) {
  IdentifierSettings s;
  s.method = "uniform-field";
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  s.max_segment_samples = 50;
  Identifier id(s);
  for (std::uint64_t i = 0; i < 100000; ++i) {
    RawSample r;
    r.array_id = 1;
    r.sequence = i;
    r.phase = Phase::CalibrationManoeuvre;
    id.onSample(r);
  }
  EXPECT_EQ(id.manoeuvreSamples(), 50u);  // 100 000 samples used to be kept (57 MB)
}

}  // namespace
}  // namespace magtensor
