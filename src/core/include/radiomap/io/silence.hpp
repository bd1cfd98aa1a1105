#pragma once
/// @file silence.hpp
/// SilenceStdStreams: swallows what a library prints on std::cout / std::cerr while it lives, e.g. OctoMap's
/// "Reading binary octree type OcTree" (Debian builds OctoMap with its debug strings on), so that `radiomap -q`
/// prints nothing but errors and stdout carries only what a command means to print. radiomap's own messages use
/// C stdio (fprintf) and are not affected. Not for use while other threads write to std::cout / std::cerr.
#include <iostream>
#include <sstream>

namespace radiomap::io {

class SilenceStdStreams {
 public:
  SilenceStdStreams() : out_(std::cout.rdbuf(sink_.rdbuf())), err_(std::cerr.rdbuf(sink_.rdbuf())) {}
  ~SilenceStdStreams() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
  }
  SilenceStdStreams(const SilenceStdStreams&) = delete;
  SilenceStdStreams& operator=(const SilenceStdStreams&) = delete;

 private:
  std::ostringstream sink_;
  std::streambuf* out_;
  std::streambuf* err_;
};

}  // namespace radiomap::io
