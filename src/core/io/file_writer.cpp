// FileWriter: buffered write(2) with every error checked (file_writer.hpp).
#include "radiomap/io/file_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "radiomap/error.hpp"

namespace radiomap::io {
namespace {
constexpr std::size_t kBufferBytes = 1 << 20;
}

std::string errno_text(int errnum) {
  switch (errnum) {
    case ENOSPC:
      return "no space left on device";
    case EDQUOT:
      return "disk quota exceeded";
    case EFBIG:
      return "file too large";
    case EIO:
      return "input/output error";
    case EROFS:
      return "read-only file system";
    default:
      break;
  }
  std::string s = std::strerror(errnum);
  if (!s.empty() && s[0] >= 'A' && s[0] <= 'Z') s[0] = static_cast<char>(s[0] - 'A' + 'a');
  return s;
}

FileWriter::FileWriter(const std::string& path) : path_(path) {
  do {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throw IoError(path_ + ": cannot open for writing: " + errno_text(errno));
  buffer_.reserve(kBufferBytes);
}

FileWriter::~FileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void FileWriter::fail(const char* what, int errnum) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
  throw IoError(path_ + ": cannot " + what + ": " + errno_text(errnum));
}

void FileWriter::write_all(const char* p, std::size_t left) {
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write", errno);
    }
    if (n == 0) fail("write", ENOSPC);  // a regular file accepts nothing more only when the device is full
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void FileWriter::flush() {
  write_all(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void FileWriter::write(std::string_view bytes) {
  if (fd_ < 0) throw UsageError(path_ + ": FileWriter::write after close");
  if (buffer_.size() + bytes.size() > kBufferBytes) flush();
  if (bytes.size() >= kBufferBytes) {
    write_all(bytes.data(), bytes.size());
    return;
  }
  buffer_.append(bytes.data(), bytes.size());
}

void FileWriter::printf(const char* format, ...) {
  char small[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(small, sizeof small, format, args);
  va_end(args);
  if (n < 0) throw UsageError(path_ + ": bad format string");
  if (static_cast<std::size_t>(n) < sizeof small) {
    write(small, static_cast<std::size_t>(n));
    return;
  }
  std::string big(static_cast<std::size_t>(n) + 1, '\0');
  va_start(args, format);
  std::vsnprintf(big.data(), big.size(), format, args);
  va_end(args);
  write(big.data(), static_cast<std::size_t>(n));
}

void FileWriter::zeros(std::size_t count) {
  const char zero[4096] = {};
  while (count > 0) {
    const std::size_t n = count < sizeof zero ? count : sizeof zero;
    write(zero, n);
    count -= n;
  }
}

void FileWriter::close(bool durable) {
  if (fd_ < 0) throw UsageError(path_ + ": FileWriter::close twice");
  flush();
  if (durable && ::fsync(fd_) != 0) fail("write (fsync)", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0 && errno != EINTR) throw IoError(path_ + ": cannot write (close): " + errno_text(errno));
}

void write_file(const std::string& path, std::string_view bytes, bool durable) {
  FileWriter w(path);
  w.write(bytes);
  w.close(durable);
}

void sync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw IoError(dir + ": cannot open the directory to sync it: " + errno_text(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && err != EINVAL) throw IoError(dir + ": cannot sync the directory: " + errno_text(err));
}

void sync_tree(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string p = it->path().string();
    const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(p + ": cannot open to sync it: " + errno_text(errno));
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0) throw IoError(p + ": cannot write (fsync): " + errno_text(err));
  }
  if (ec) throw IoError(dir + ": cannot list to sync it: " + ec.message());
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec)) sync_directory(it->path().string());
  sync_directory(dir);
}

}  // namespace radiomap::io
