#include "sha256.hpp"

#include <openssl/evp.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "radiomap/error.hpp"

namespace radiomap::maps::detail {
namespace {

struct Ctx {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  Ctx() {
    if (!ctx || EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) != 1) throw IoError("OpenSSL: cannot start SHA-256");
  }
  ~Ctx() { EVP_MD_CTX_free(ctx); }
  Ctx(const Ctx&) = delete;
  Ctx& operator=(const Ctx&) = delete;
  void update(const void* data, std::size_t n) {
    if (EVP_DigestUpdate(ctx, data, n) != 1) throw IoError("OpenSSL: SHA-256 update failed");
  }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (EVP_DigestFinal_ex(ctx, md, &len) != 1) throw IoError("OpenSSL: SHA-256 final failed");
    static const char* kHex = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < len; ++i) {
      out += kHex[md[i] >> 4];
      out += kHex[md[i] & 15];
    }
    return out;
  }
};

}  // namespace

std::string sha256_file(const std::string& path, std::uint64_t* bytes) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(path, "cannot open for reading");
  Ctx ctx;
  constexpr std::size_t kBuffer = 1 << 18;
  const std::unique_ptr<unsigned char[]> buf(new unsigned char[kBuffer]);  // not zeroed: read into at once
  std::uint64_t total = 0;
  while (true) {
    const std::size_t n = std::fread(buf.get(), 1, kBuffer, f.get());
    if (n > 0) ctx.update(buf.get(), n);
    total += n;
    if (n < kBuffer) {
      if (std::ferror(f.get())) throw InputError(path, "read error");
      break;
    }
  }
  if (bytes) *bytes = total;
  return ctx.hex();
}

std::string sha256_bytes(const std::string& data) {
  Ctx ctx;
  ctx.update(data.data(), data.size());
  return ctx.hex();
}

}  // namespace radiomap::maps::detail
