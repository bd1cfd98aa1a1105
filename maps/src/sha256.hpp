#pragma once
// SHA-256 through OpenSSL libcrypto's EVP interface (internal to radiomap_maps).
#include <cstdint>
#include <string>

namespace radiomap::maps::detail {

/// Hex SHA-256 of a file's bytes and its size. Throws InputError(path, ...) when it cannot be read.
std::string sha256_file(const std::string& path, std::uint64_t* bytes = nullptr);
/// Hex SHA-256 of a byte string.
std::string sha256_bytes(const std::string& data);

}  // namespace radiomap::maps::detail
