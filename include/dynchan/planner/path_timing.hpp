// SPDX-License-Identifier: MIT
// When the robot arrives along a funnel path, by the time model of its time-stamped polyline,
// without sampling it: what plan() ranks its candidate channels by.
#pragma once

#include "dynchan/funnel/funnel.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/search/speed_profile.hpp"

namespace dynchan {

/// The last time stamp of time_stamps(profile, sample_path(path, step_m), v0, heading), computed
/// piece by piece instead of sample by sample: a segment's samples are collinear, so it is one
/// stretch; an arc's chords are of one length and turn by one angle, so from the chord that starts
/// at that corner's speed on, each takes the same time. Equal to the sampled value up to rounding
/// (the tests bound the difference). 0 for a path without pieces. Requires step_m > 0.
double sampled_arrival_s(const SpeedProfile& profile, const FunnelPath& path, double step_m, double v0, Vec2 heading);

}  // namespace dynchan
