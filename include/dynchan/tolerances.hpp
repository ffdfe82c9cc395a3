// SPDX-License-Identifier: MIT
// Named numerical tolerances, in one place. Units are metres and seconds.
#pragma once

namespace dynchan::tol {

/// Lengths below this are treated as zero (1 nm: far below any pedestrian spacing, far above
/// the rounding of coordinates up to 1e6 m, whose spacing is about 1e-10 m).
inline constexpr double length_m = 1e-9;
/// Relative velocities whose square is below this are "equal velocities" for gate intervals.
inline constexpr double speed_sq = 1e-18;
/// Times closer than this are taken as equal (1 ns: far below any step of a plan, far above the
/// rounding of two sums that time one point of a path).
inline constexpr double time_s = 1e-9;
/// Angles below this are treated as straight (radians).
inline constexpr double angle_rad = 1e-9;

}  // namespace dynchan::tol
