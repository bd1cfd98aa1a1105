// StoreLock: flock(2) on `.NAME.lock` beside the store (store_lock.hpp).
#include "radiomap/maps/store_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <thread>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"

namespace fs = std::filesystem;

namespace radiomap::maps {
namespace {

std::string holder_of(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos ? std::string("unknown pid")
                                                                                 : "pid " + pid;
}

}  // namespace

std::string StoreLock::lock_path(const std::string& store_dir) {
  const fs::path out = fs::path(store_dir).lexically_normal();
  const fs::path name = out.filename().empty() ? out.parent_path().filename() : out.filename();
  const fs::path dir = out.filename().empty() ? out.parent_path() : out;
  const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
  return (parent / ("." + name.string() + ".lock")).string();
}

StoreLock StoreLock::acquire(const std::string& store_dir, const LockOptions& options) {
  const std::string path = lock_path(store_dir);
  int fd = -1;
  do {
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) throw IoError(path + ": cannot open the store's lock file: " + io::errno_text(errno));
  StoreLock lock(fd);
  const auto t0 = std::chrono::steady_clock::now();
  bool told = false;
  for (;;) {
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) break;
    if (errno == EINTR) continue;
    if (errno != EWOULDBLOCK) throw IoError(path + ": cannot lock the store: " + io::errno_text(errno));
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string holder = holder_of(fd);
    if (options.timeout_s == 0)
      throw IoError(store_dir + ": another radiomap (" + holder + ") is writing this store (lock " + path +
                    "); refused without waiting (--no-wait)");
    if (options.timeout_s > 0 && waited >= options.timeout_s)
      throw IoError(store_dir + ": another radiomap (" + holder + ") is still writing this store after " +
                    std::to_string(static_cast<long>(options.timeout_s)) + " s (lock " + path +
                    "); gave up (--lock-timeout)");
    if (!told && options.on_wait) {
      options.on_wait(store_dir + ": another radiomap (" + holder +
                      ") is writing this store; waiting for it to finish (--no-wait or --lock-timeout S to refuse)");
      told = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Holder's PID for the messages of the next writers (best effort: the lock, not this text, is what counts).
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    // nothing: an unwritten PID only makes the messages say "unknown pid"
  }
  return lock;
}

StoreLock::StoreLock(StoreLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
StoreLock& StoreLock::operator=(StoreLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}
StoreLock::~StoreLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace radiomap::maps
