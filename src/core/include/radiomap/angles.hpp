#pragma once
/// @file angles.hpp
/// The one definition of pi and the degree/radian conversions. The conversions keep the order of operations the
/// code has always used (deg * pi / 180, rad * 180 / pi), so results are the same to the bit.
namespace radiomap {

inline constexpr double kPi = 3.14159265358979323846;

/// [deg] -> [rad]
constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
/// [rad] -> [deg]
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace radiomap
