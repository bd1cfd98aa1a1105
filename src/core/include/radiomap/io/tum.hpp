#pragma once
/// @file tum.hpp
/// TUM RGB-D trajectory format: one pose per line, "stamp x y z qx qy qz qw" (seconds, metres, unit
/// quaternion, T_map_robot). Lines starting with '#' and blank lines are skipped.
#include <string>

#include "radiomap/types.hpp"

namespace radiomap::io {

/// Reads a TUM file. Throws InputError naming file, line and field on: a wrong field count, a field that is not
/// a finite number (NaN included), a quaternion whose norm is not within 1e-3 of 1 (it is renormalised when it
/// is), a timestamp not strictly greater than the previous one, or a file with no pose.
Trajectory read_tum(const std::string& path);

/// Writes a TUM file (9 significant decimals for stamps, 6 for metres, 9 for quaternions). Throws IoError.
void write_tum(const std::string& path, const Trajectory& trajectory, const std::string& header_comment = "");

}  // namespace radiomap::io
