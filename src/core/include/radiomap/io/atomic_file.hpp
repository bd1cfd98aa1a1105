#pragma once
/// @file atomic_file.hpp
/// Publishing a file whole or not at all (the error policy's "nothing partial is written", README).
///
/// The file is written under a temporary name in the same folder, `.<stem>.tmp-<pid><extension>` (hidden; the
/// extension is kept so that writers which pick a format from it, such as cv::imwrite, still work), then renamed
/// onto the final path, which on POSIX replaces an existing file atomically: a reader sees the old file or the new
/// one, never a mixture. When anything fails the temporary is removed and the final path is left as it was.
#include <functional>
#include <string>
#include <string_view>

namespace radiomap::io {

/// The temporary sibling publish_file() writes for `path`.
std::string temporary_sibling(const std::string& path);

/// Calls `write(tmp)` to fill temporary_sibling(path), then renames it onto `path`. Rethrows what `write` throws
/// and throws IoError naming `path` when the rename fails; in both cases the temporary is removed first.
void publish_file(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

/// publish_file() of exactly `bytes` (binary). Throws IoError naming `path` when it cannot be written.
void write_file_atomic(const std::string& path, std::string_view bytes);

}  // namespace radiomap::io
