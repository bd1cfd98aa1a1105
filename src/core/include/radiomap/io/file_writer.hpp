#pragma once
/// @file file_writer.hpp
/// Writing files with every failure of the machine reported (README "Error policy", issue 15).
///
/// Plain buffered write(2) calls, never a memory map: a write into a full file system through mmap raises SIGBUS
/// and kills the process without a message; write(2) returns ENOSPC instead. Every write, fsync and close is
/// checked, and a failure throws IoError "<path>: cannot write: no space left on device" (the errno in words).
/// Out of memory while producing a file is std::bad_alloc, left to the caller (the command reports it as such).
#include <cstddef>
#include <string>
#include <string_view>

namespace radiomap::io {

/// The errno in lower-case words ("no space left on device", "disk quota exceeded", ...), for messages.
std::string errno_text(int errnum);

/// A file opened for writing (created or truncated). Not copyable. Throws IoError naming the path on any failure.
class FileWriter {
 public:
  explicit FileWriter(const std::string& path);
  ~FileWriter();  ///< closes without checking when close() was not called (the caller is already failing)
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;

  void write(std::string_view bytes);
  void write(const void* data, std::size_t size) { write(std::string_view(static_cast<const char*>(data), size)); }
  /// Appends printf-formatted text.
  void printf(const char* format, ...) __attribute__((format(printf, 2, 3)));
  /// Appends `count` zero bytes.
  void zeros(std::size_t count);
  /// Flushes, optionally fsync()s (durable = the bytes are on the device when this returns), and closes.
  void close(bool durable = false);
  const std::string& path() const { return path_; }

 private:
  void flush();
  void write_all(const char* data, std::size_t size);
  [[noreturn]] void fail(const char* what, int errnum);
  std::string path_;
  std::string buffer_;
  int fd_ = -1;
};

/// Writes `bytes` to `path` (created or truncated) through a FileWriter.
void write_file(const std::string& path, std::string_view bytes, bool durable = false);

/// fsync()s the directory itself (its entries: files created or renamed in it). Throws IoError.
void sync_directory(const std::string& dir);
/// fsync()s every regular file and directory under `dir` (and `dir`): what a publish by rename needs first so that the
/// published tree is on the device, and where a file system that reports a full disk only at write-back says so.
/// Throws IoError naming the file.
void sync_tree(const std::string& dir);

}  // namespace radiomap::io
