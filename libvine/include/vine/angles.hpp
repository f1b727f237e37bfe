#pragma once
// pi and the degree conversions, defined once for the project. C++17 has no std::numbers::pi,
// and M_PI is POSIX, not standard C++ (EIGEN_PI is the same value, but an Eigen macro).
namespace vine {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kDegPerRad = 180.0 / kPi;

}  // namespace vine
