// Output files (components/dds safe_file.hpp): planted symlinks, hard links, FIFOs, other
// users' files and directories are refused naming the file, and left untouched; our own
// outputs are created and replaced; state files are replaced atomically.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "magtensor/dds/safe_file.hpp"

namespace magtensor {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/magtensor-safe-file-XXXXXX";
    path = ::mkdtemp(t);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::string bytesOf(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
void put(const std::string& p, const std::string& b) { std::ofstream(p, std::ios::binary | std::ios::trunc) << b; }

// The refusal message of `f()`, "" if it did not throw.
template <typename F>
std::string refusal(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SafeFile, OwnOutputIsCreatedThenReplaced) {
  TempDir t;
  const std::string p = t.path + "/out.csv";
  {
    dds::OutputFile out(p);
    EXPECT_TRUE(out.is_open());
    out << "first run, a longer line\n";
    out.close();
    EXPECT_FALSE(out.is_open());
  }
  EXPECT_EQ(bytesOf(p), "first run, a longer line\n");
  dds::OutputFile out;
  out.open(p);
  std::ostringstream expected;
  for (int i = 0; i < 100000; ++i) {  // several buffers
    out << i << "\n";
    expected << i << "\n";
  }
  out.close();
  EXPECT_EQ(bytesOf(p), expected.str()) << "replaced, not appended";
}

TEST(SafeFile, PlantedSymlinkIsRefusedNamingTheFileAndItsTargetIsUntouched) {
  TempDir t;
  const std::string victim = t.path + "/victim", link = t.path + "/out.csv";
  put(victim, "precious");
  ASSERT_EQ(::symlink(victim.c_str(), link.c_str()), 0);
  const std::string why = refusal([&] { dds::OutputFile out(link); });
  EXPECT_NE(why.find("'" + link + "'"), std::string::npos) << why;
  EXPECT_NE(why.find("symlink"), std::string::npos) << why;
  EXPECT_EQ(bytesOf(victim), "precious");
  EXPECT_TRUE(fs::is_symlink(link));
  // A dangling symlink must not create its target either.
  const std::string nowhere = t.path + "/created-by-attacker", dangling = t.path + "/rec.csv";
  ASSERT_EQ(::symlink(nowhere.c_str(), dangling.c_str()), 0);
  EXPECT_NE(refusal([&] { dds::openOutputFile(dangling); }).find("symlink"), std::string::npos);
  EXPECT_FALSE(fs::exists(nowhere));
}

TEST(SafeFile, HardLinksFifosAndDirectoriesAreRefusedWithoutBlockingOrTouchingThem) {
  TempDir t;
  const std::string a = t.path + "/a", b = t.path + "/b", fifo = t.path + "/fifo";
  put(a, "precious");
  ASSERT_EQ(::link(a.c_str(), b.c_str()), 0);
  EXPECT_NE(refusal([&] { dds::OutputFile out(b); }).find("2 hard links"), std::string::npos);
  EXPECT_EQ(bytesOf(a), "precious");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_NE(refusal([&] { dds::OutputFile out(fifo); }).find("not a regular file"), std::string::npos)
      << "a FIFO with no reader must be refused, not block the open";
  EXPECT_NE(refusal([&] { dds::OutputFile out(t.path); }).find("is a directory"), std::string::npos);
  EXPECT_NE(refusal([&] { dds::OutputFile out(t.path + "/missing/out.csv"); }).find("missing/out.csv"),
            std::string::npos);
}

TEST(SafeFile, AnotherUsersFileIsNotReplaced) {
  // The rule, for any user:
  const unsigned me = 1000, other = 1001;
  EXPECT_EQ(dds::replaceRefusal(S_IFREG | 0644, me, 1, me), "");
  EXPECT_NE(dds::replaceRefusal(S_IFREG | 0644, other, 1, me).find("belongs to uid 1001"), std::string::npos);
  EXPECT_NE(dds::replaceRefusal(S_IFREG | 0666, other, 1, me), "") << "world-writable does not make it ours";
  EXPECT_NE(dds::replaceRefusal(S_IFLNK | 0777, me, 1, me).find("symlink"), std::string::npos);
  EXPECT_NE(dds::replaceRefusal(S_IFCHR | 0666, me, 1, me).find("device"), std::string::npos);
  // And on a real file when we may give one away (root: tests run under /work/wt/isolated).
  if (::geteuid() == 0) {
    TempDir t;
    const std::string p = t.path + "/theirs.csv";
    put(p, "theirs");
    ASSERT_EQ(::chown(p.c_str(), 65534, 65534), 0);
    EXPECT_NE(refusal([&] { dds::OutputFile out(p); }).find("belongs to uid 65534"), std::string::npos);
    EXPECT_NE(refusal([&] { dds::writeFileAtomically(p, "x"); }).find("belongs to uid 65534"), std::string::npos);
    EXPECT_EQ(bytesOf(p), "theirs");
    const std::string d = t.path + "/their-dir";
    fs::create_directory(d);
    ASSERT_EQ(::chown(d.c_str(), 65534, 65534), 0);
    EXPECT_NE(refusal([&] { dds::prepareOutputDirectory(d); }).find("belongs to uid 65534"), std::string::npos);
  }
}

TEST(SafeFile, StateFilesAreReplacedAtomicallyAndNeverThroughASymlink) {
  TempDir t;
  const std::string p = t.path + "/calibration.state";
  dds::writeFileAtomically(p, "one");
  dds::writeFileAtomically(p, "two, longer");
  EXPECT_EQ(bytesOf(p), "two, longer");
  int files = 0;
  for (auto it = fs::directory_iterator(t.path); it != fs::directory_iterator(); ++it) ++files;
  EXPECT_EQ(files, 1) << "no temporary file left behind";
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(fs::status(p).permissions(), static_cast<fs::perms>(0644 & ~mask));
  const std::string victim = t.path + "/victim", link = t.path + "/unit.service";
  put(victim, "precious");
  ASSERT_EQ(::symlink(victim.c_str(), link.c_str()), 0);
  const std::string why = refusal([&] { dds::writeFileAtomically(link, "evil"); });
  EXPECT_NE(why.find("'" + link + "': is a symlink"), std::string::npos) << why;
  EXPECT_EQ(bytesOf(victim), "precious");
  EXPECT_TRUE(fs::is_symlink(link)) << "not replaced either";
}

TEST(SafeFile, OutputDirectoriesAreCreatedOrOursAndNeverSymlinks) {
  TempDir t;
  const std::string nested = t.path + "/a/b/rec";
  dds::prepareOutputDirectory(nested);
  EXPECT_TRUE(fs::is_directory(nested));
  dds::prepareOutputDirectory(nested);  // existing and ours: fine
  const std::string victim = t.path + "/victim-dir", link = t.path + "/rec-link";
  fs::create_directory(victim);
  ASSERT_EQ(::symlink(victim.c_str(), link.c_str()), 0);
  EXPECT_NE(refusal([&] { dds::prepareOutputDirectory(link); }).find("'" + link + "': is a symlink"),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(victim));
  put(t.path + "/plain", "x");
  EXPECT_NE(refusal([&] { dds::prepareOutputDirectory(t.path + "/plain"); }).find("not a directory"),
            std::string::npos);
}

}  // namespace
}  // namespace magtensor
