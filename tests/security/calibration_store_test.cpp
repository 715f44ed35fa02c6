// The calibration kept on disk: round trip, torn and corrupt files, symlinks.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "magtensor/core/calibration_check.hpp"
#include "magtensor/dds/calibration_store.hpp"
#include "magtensor/dds/convert.hpp"

namespace magtensor {
namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/magtensor-store-XXXXXX";
    path = ::mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

msg::Calibration sample() {
  Calibration c;
  c.method = "uniform-field";
  c.kind = CalibrationKind::Linearised;
  for (int i = 0; i < 27; ++i) c.ef.E(i / 9, i % 9) = 1e-4 * (i + 1);
  c.version = calibrationVersion(1'800'000'000'000, 3);
  c.pinning = "pinned, with \"quotes\", commas";
  return dds::toMsg(c, 1, "identification-uniform-field", 42);
}

std::string bytesOf(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
void put(const std::string& p, const std::string& b) { std::ofstream(p, std::ios::binary | std::ios::trunc) << b; }

TEST(CalibrationStore, RoundTripIsExactAndLeavesNoTemporaryFiles) {
  TempDir t;
  const std::string p = t.path + "/calibration.state";
  EXPECT_FALSE(dds::loadCalibrationFile(p)) << "a missing file is no calibration, not an error";
  dds::saveCalibrationFile(p, sample());
  dds::saveCalibrationFile(p, sample());  // replaces atomically
  auto r = dds::loadCalibrationFile(p);
  ASSERT_TRUE(r);
  ASSERT_TRUE(std::holds_alternative<msg::Calibration>(*r)) << std::get<std::string>(*r);
  EXPECT_TRUE(std::get<msg::Calibration>(*r) == sample());
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(t.path)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(CalibrationStore, TornAndCorruptFilesAreRefusedWithAReason) {
  TempDir t;
  const std::string p = t.path + "/calibration.state";
  dds::saveCalibrationFile(p, sample());
  const std::string good = bytesOf(p);
  auto reason = [&](const std::string& bytes) {
    put(p, bytes);
    auto r = dds::loadCalibrationFile(p);
    EXPECT_TRUE(r);
    return r && std::holds_alternative<std::string>(*r) ? std::get<std::string>(*r) : std::string();
  };
  EXPECT_NE(reason(good.substr(0, good.size() - 7)).find("torn"), std::string::npos);
  std::string flipped = good;
  flipped[flipped.size() - 20] ^= 0x40;
  EXPECT_NE(reason(flipped).find("checksum"), std::string::npos);
  EXPECT_NE(reason("").find("no header"), std::string::npos);
  EXPECT_NE(reason("garbage\n123").find("header"), std::string::npos);
}

TEST(CalibrationStore, SymlinksAreNeitherFollowedNorWrittenThrough) {
  TempDir t;
  const std::string victim = t.path + "/victim", link = t.path + "/calibration.state";
  put(victim, "precious");
  ASSERT_EQ(::symlink(victim.c_str(), link.c_str()), 0);
  EXPECT_THROW(dds::saveCalibrationFile(link, sample()), std::runtime_error);
  EXPECT_EQ(bytesOf(victim), "precious");
  auto r = dds::loadCalibrationFile(link);
  ASSERT_TRUE(r);
  EXPECT_TRUE(std::holds_alternative<std::string>(*r));
}

}  // namespace
}  // namespace magtensor
