#include "radiomap/error.hpp"

namespace radiomap {
namespace {
std::string format(const std::string& file, std::size_t line, const std::string& field, const std::string& problem) {
  std::string msg = file.empty() ? std::string("<input>") : file;
  if (line > 0) msg += ":" + std::to_string(line);
  if (!field.empty()) msg += ": field '" + field + "'";
  msg += ": " + problem;
  return msg;
}
}  // namespace

InputError::InputError(const std::string& file, std::size_t line, const std::string& field, const std::string& problem)
    : Error(format(file, line, field, problem)), file_(file), line_(line) {}

InputError::InputError(const std::string& file, const std::string& problem)
    : Error(format(file, 0, "", problem)), file_(file) {}

}  // namespace radiomap
