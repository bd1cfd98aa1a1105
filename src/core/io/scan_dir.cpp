#include "radiomap/io/scan_dir.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "radiomap/error.hpp"
#include "radiomap/io/kitti_poses.hpp"

namespace fs = std::filesystem;

namespace radiomap::io {

bool is_scan_file_name(const std::string& name) {
  const std::string ext = fs::path(name).extension().string();
  return ext == ".pcd" || ext == ".ply" || ext == ".bin";
}

ScanDirectory list_scans(const std::string& dir, const std::string& times_path, bool skip_non_monotonic) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "not a directory of scan files");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (is_scan_file_name(name)) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) throw InputError(dir, "no scan file (.pcd, .ply or .bin) in the directory");

  ScanDirectory out;
  std::string times = times_path;
  if (times.empty() && fs::is_regular_file(fs::path(dir) / "times.txt")) times = (fs::path(dir) / "times.txt").string();
  if (times.empty() && fs::is_regular_file(fs::path(dir).lexically_normal().parent_path() / "times.txt"))
    times = (fs::path(dir).lexically_normal().parent_path() / "times.txt").string();
  if (fs::path(dir).filename() == "" && times.empty()) {
    // "dir/" form: the parent is one more level up.
    const fs::path p = fs::path(dir).parent_path().parent_path() / "times.txt";
    if (fs::is_regular_file(p)) times = p.string();
  }
  if (!times.empty()) {
    const std::vector<double> stamps = skip_non_monotonic ? read_times_unordered(times) : read_times(times);
    if (stamps.size() != names.size())
      throw InputError(times, std::to_string(stamps.size()) + " stamps but " + std::to_string(names.size()) +
                                  " scan files in " + dir);
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!out.files.empty() && !(stamps[i] > out.files.back().stamp)) {
        ++out.non_monotonic_skipped;
        continue;
      }
      out.files.push_back({(fs::path(dir) / names[i]).string(), stamps[i]});
    }
    out.times_source = times;
    return out;
  }
  for (const auto& name : names) {
    const std::string stem = fs::path(name).stem().string();
    const std::string path = (fs::path(dir) / name).string();
    char* end = nullptr;
    const double v = std::strtod(stem.c_str(), &end);
    if (stem.empty() || end != stem.c_str() + stem.size() || !std::isfinite(v))
      throw InputError(path, "no times file (" + dir + "/times.txt) and the file name is not a timestamp");
    const bool is_integer = stem.find_first_not_of("0123456789") == std::string::npos;
    const double stamp = (is_integer && stem.size() >= 16) ? v * 1e-9 : v;
    if (!out.files.empty() && !(stamp > out.files.back().stamp)) {
      if (!skip_non_monotonic) throw InputError(path, "timestamp of the file name is not after the previous file's");
      ++out.non_monotonic_skipped;
      continue;
    }
    out.files.push_back({path, stamp});
  }
  out.times_source = "file names";
  return out;
}

}  // namespace radiomap::io
