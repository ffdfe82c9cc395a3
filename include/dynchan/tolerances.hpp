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

// The funnel (src/funnel/) and plan()'s checks of its path.

/// Depth (m) below which a path piece counts as touching a circle, not entering it: well above
/// the rounding of tangent points at coordinates up to 1e6 m, well below length_m.
inline constexpr double enter_depth_m = 0.25 * length_m;
/// Angular noise below which a "negative" turn on a circle is rounding, not a real wrap (rad).
/// Decisions are made on tangent directions, sweeps on tangent points, and the two can disagree
/// by a few ulps; without this a grazing wrap would become a full turn.
inline constexpr double sweep_noise_rad = 1e-7;
/// Relative tolerance for "two circles touch" (make_circles_consistent shrinks overlapping
/// portal ends, and same-side neighbours that swallow one another, to exactly touching).
inline constexpr double touch_relative = 1e-9;
/// Relative slack when testing the circles' consistency conditions (and so whether a tangent
/// between two circles exists), so that rounding after a shrink does not trigger another one.
inline constexpr double consistency_relative = 1e-12;
/// How far (m) a circle that would close a gate's gap out of order is kept from that gap, so that
/// the path passes it rather than touching the gate there: far above the rounding of tangent
/// points, negligible against any clearance.
inline constexpr double out_of_order_clearance_m = 1e-6;
/// How far (m) a path may reach into a clearance circle before plan() plans it again: far below
/// any clearance that matters, far above the rounding of the tangents that touch the circles.
inline constexpr double circle_entry_m = 1e-6;

}  // namespace dynchan::tol
