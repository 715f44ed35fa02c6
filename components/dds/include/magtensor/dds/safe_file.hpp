#pragma once
// Files the suite writes (recordings, record files, CSV outputs, state files, unit files),
// opened so that nobody else's planted name decides where the bytes go. DDS-free (its own small
// library, magtensor_safe_file), so DDS-free tools use it too. Every refusal throws
// std::runtime_error naming the file and the reason.
//
// Overwrite rule (the same for every output): a path that does not exist is created (mode
// 0644 minus umask); an existing *regular file owned by the caller with one link* is replaced
// (re-running a tool replaces its own previous output). Anything else is refused and left
// untouched: a symlink (never followed, whatever it points to), a directory, FIFO, socket or
// device, a file owned by another user, a file with other hard links.
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace magtensor::dds {

// The rule itself: why an existing file (its st_mode, owner, link count) may not be replaced by
// user `me`; "" when it may.
std::string replaceRefusal(unsigned mode, unsigned owner, unsigned long links, unsigned me);

// Opens `path` for writing under the rule above; returns the file descriptor (O_CLOEXEC).
// The symlink check is O_NOFOLLOW on the open itself and the other checks are fstat() of the
// opened descriptor, so a name swapped between a check and the open cannot redirect it.
int openOutputFile(const std::string& path);

// An output directory: created (0755 minus umask) when missing, otherwise it must be a real
// directory (not a symlink) owned by the caller (or by root: "/", "/tmp" parents are not
// checked, only `dir` itself).
void prepareOutputDirectory(const std::string& dir);

// Replaces `path` with `bytes` atomically: a fresh temp file in the same directory
// (mkstemp: O_EXCL, never an existing name), write, fsync, rename over `path`, fsync of the
// directory. A reader sees the old or the new content, never a torn file. `path` itself is
// refused if it exists and is not a regular file owned by the caller (a symlink is not replaced).
void writeFileAtomically(const std::string& path, const std::string& bytes);

// A buffered std::ostream over openOutputFile(): use like std::ofstream (`<<`, `!out`,
// is_open(), close()). Write errors set badbit; close() reports them by throwing, naming the file.
class OutputFile : public std::ostream {
 public:
  OutputFile();
  explicit OutputFile(const std::string& path);  // throws as openOutputFile()
  ~OutputFile() override;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void open(const std::string& path);  // throws as openOutputFile()
  bool is_open() const { return buf_.fd >= 0; }
  // Flushes, fsyncs and closes; throws std::runtime_error naming the file if any write failed.
  void close();
  const std::string& path() const { return path_; }

 private:
  struct FdBuf : std::streambuf {
    int fd = -1;
    bool failed = false;
    std::vector<char> buffer = std::vector<char>(1 << 16);
    FdBuf() { setp(buffer.data(), buffer.data() + buffer.size()); }
    int_type overflow(int_type ch) override;
    int sync() override;
    bool drain();
  };
  FdBuf buf_;
  std::string path_;
};

}  // namespace magtensor::dds
