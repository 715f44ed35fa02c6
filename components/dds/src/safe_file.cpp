#include "magtensor/dds/safe_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace magtensor::dds {

namespace {

[[noreturn]] void refuse(const std::string& what, const std::string& path, const std::string& why) {
  throw std::runtime_error(what + " '" + path + "': " + why);
}

std::string errnoText() { return std::strerror(errno); }

std::string whyNotReplaceable(const struct stat& st) {
  return replaceRefusal(st.st_mode, st.st_uid, st.st_nlink, ::geteuid());
}

bool writeAll(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

std::string parentOf(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : ".";
}

}  // namespace

std::string replaceRefusal(unsigned mode, unsigned owner, unsigned long links, unsigned me) {
  if (S_ISLNK(mode)) return "is a symlink; refusing to write through it";
  if (S_ISDIR(mode)) return "is a directory";
  if (!S_ISREG(mode)) return "is not a regular file (FIFO, socket or device); refusing to write to it";
  if (owner != me)
    return "belongs to uid " + std::to_string(owner) + ", not to us (uid " + std::to_string(me) +
           "); refusing to replace it";
  if (links > 1) return "has " + std::to_string(links) + " hard links; refusing to replace it";
  return "";
}

int openOutputFile(const std::string& path) {
  // O_NOFOLLOW: a symlink as the last component fails with ELOOP instead of being followed.
  // O_NONBLOCK: a planted FIFO must not block the open (cleared below for a regular file).
  // No O_TRUNC yet: nothing is changed until the opened file passed the checks.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY | O_NONBLOCK, 0644);
  if (fd < 0) {
    const int e = errno;
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0)  // a symlink (ELOOP), directory (EISDIR), FIFO (ENXIO), ...
      if (const std::string why = whyNotReplaceable(st); !why.empty()) refuse("output file", path, why);
    errno = e;
    refuse("output file", path, "cannot open for writing: " + errnoText());
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string e = errnoText();
    ::close(fd);
    refuse("output file", path, "cannot stat: " + e);
  }
  if (const std::string why = whyNotReplaceable(st); !why.empty()) {
    ::close(fd);
    refuse("output file", path, why);
  }
  if (::ftruncate(fd, 0) != 0 || ::fcntl(fd, F_SETFL, 0) != 0) {
    const std::string e = errnoText();
    ::close(fd);
    refuse("output file", path, "cannot truncate: " + e);
  }
  return fd;
}

void prepareOutputDirectory(const std::string& dir) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) refuse("output directory", dir, "cannot create or use: " + errnoText());
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) refuse("output directory", dir, "cannot create: " + ec.message());
    if (::lstat(dir.c_str(), &st) != 0) refuse("output directory", dir, errnoText());
  }
  if (S_ISLNK(st.st_mode)) refuse("output directory", dir, "is a symlink; refusing to write into it");
  if (!S_ISDIR(st.st_mode)) refuse("output directory", dir, "exists and is not a directory");
  if (st.st_uid != ::geteuid() && st.st_uid != 0)
    refuse("output directory", dir, "belongs to uid " + std::to_string(st.st_uid) + ", not to us (uid " +
                                        std::to_string(::geteuid()) + "); refusing to write into it");
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (const std::string why = whyNotReplaceable(st); !why.empty()) refuse("file", path, why);
  } else if (errno != ENOENT) {
    refuse("file", path, errnoText());
  }
  const std::string dir = parentOf(path);
  std::string tmp = (std::filesystem::path(dir) / ("." + std::filesystem::path(path).filename().string() + ".XXXXXX"))
                        .string();
  std::vector<char> name(tmp.begin(), tmp.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());  // O_CREAT|O_EXCL, mode 0600
  if (fd < 0) refuse("file", path, "cannot create a temporary file in '" + dir + "': " + errnoText());
  tmp = name.data();
  // mkstemp makes 0600; a state or unit file gets the usual 0644 minus umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (!writeAll(fd, bytes.data(), bytes.size()) || ::fchmod(fd, 0644 & ~mask) != 0 || ::fsync(fd) != 0) {
    const std::string e = errnoText();
    ::close(fd);
    ::unlink(tmp.c_str());
    refuse("file", path, "cannot write '" + tmp + "': " + e);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string e = errnoText();
    ::unlink(tmp.c_str());
    refuse("file", path, "cannot rename '" + tmp + "' over it: " + e);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // the rename itself survives a power cut
    ::close(dfd);
  }
}

bool OutputFile::FdBuf::drain() {
  const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
  if (n > 0 && !failed && !writeAll(fd, pbase(), n)) failed = true;
  setp(buffer.data(), buffer.data() + buffer.size());
  return !failed;
}

OutputFile::FdBuf::int_type OutputFile::FdBuf::overflow(int_type ch) {
  if (fd < 0 || !drain()) return traits_type::eof();
  if (!traits_type::eq_int_type(ch, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(ch);
    pbump(1);
  }
  return traits_type::not_eof(ch);
}

int OutputFile::FdBuf::sync() { return fd >= 0 && drain() ? 0 : -1; }

OutputFile::OutputFile() : std::ostream(&buf_) {}

OutputFile::OutputFile(const std::string& path) : OutputFile() { open(path); }

OutputFile::~OutputFile() {
  if (buf_.fd >= 0) {
    buf_.drain();
    ::close(buf_.fd);
  }
}

void OutputFile::open(const std::string& path) {
  if (buf_.fd >= 0) close();
  path_ = path;
  buf_.fd = openOutputFile(path);
  buf_.failed = false;
  clear();
}

void OutputFile::close() {
  if (buf_.fd < 0) return;
  const bool ok = buf_.drain() && ::fsync(buf_.fd) == 0;
  const bool closed = ::close(buf_.fd) == 0;
  buf_.fd = -1;
  if (!ok || !closed || buf_.failed) {
    setstate(std::ios::badbit);
    throw std::runtime_error("output file '" + path_ + "': write failed: " + errnoText());
  }
}

}  // namespace magtensor::dds
