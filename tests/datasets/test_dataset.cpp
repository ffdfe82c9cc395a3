// SPDX-License-Identifier: MIT
// Dataset on hand-made tracks: interpolation, velocities, observe() against a brute-force
// reference, the cyclic timeline and frame-grid resampling.
#include <gtest/gtest.h>

#include "testkit/testkit.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/datasets/datasets.hpp"

namespace dynchan {
namespace {

/// Interpolated values are compared with this slack (m, m/s): a few ulps of coordinates ~10 m.
constexpr double interp_tol = 1e-12;

std::uint64_t test_seed() { return testkit::test_seed(); }
std::uint64_t test_count() { return static_cast<std::uint64_t>(testkit::test_count(200)); }

Track make_track(std::int64_t id, std::vector<TrackSample> samples) { return Track{PedId{id}, std::move(samples)}; }

void expect_vec_near(std::optional<Vec2> got, Vec2 want, double tol = interp_tol) {
  ASSERT_TRUE(got.has_value());
  EXPECT_NEAR(got->x, want.x, tol);
  EXPECT_NEAR(got->y, want.y, tol);
}

TEST(DatasetTrack, PositionIsInterpolatedLinearlyBetweenSamples) {
  const Track track = make_track(1, {{0.0, {0, 0}}, {1.0, {2, 4}}, {3.0, {2, 0}}});
  expect_vec_near(position_at(track, 0.5), {1, 2});
  expect_vec_near(position_at(track, 2.0), {2, 2});
  expect_vec_near(position_at(track, 2.5), {2, 1});
}

TEST(DatasetTrack, PositionAtASampleTimeIsThatSampleExactly) {
  const Track track = make_track(1, {{0.1, {0.3, 0.7}}, {0.5, {1.1, -2.9}}, {0.9, {4.7, 1.3}}});
  for (const TrackSample& s : track.samples) {
    const auto p = position_at(track, s.t_s);
    ASSERT_TRUE(p);
    EXPECT_EQ(*p, s.position);
  }
}

TEST(DatasetTrack, PositionAndVelocityDoNotExistOutsideTheSamples) {
  const Track track = make_track(1, {{1.0, {0, 0}}, {2.0, {1, 0}}});
  EXPECT_FALSE(position_at(track, 0.999));
  EXPECT_FALSE(position_at(track, 2.001));
  EXPECT_FALSE(velocity_at(track, 0.999));
  EXPECT_FALSE(velocity_at(track, 2.001));
  EXPECT_FALSE(position_at(track, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(velocity_at(track, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(position_at(Track{}, 0.0));
}

TEST(DatasetTrack, VelocityIsTheDifferenceOfTheBracketingSamplesOverTheirTimeDifference) {
  const Track track = make_track(1, {{0.0, {0, 0}}, {0.4, {0.4, 0.8}}, {1.2, {0.4, 0.0}}});
  expect_vec_near(velocity_at(track, 0.0), {1, 2});     // first sample: first segment
  expect_vec_near(velocity_at(track, 0.2), {1, 2});
  expect_vec_near(velocity_at(track, 0.4), {0, -1});    // interior sample: the segment starting there
  expect_vec_near(velocity_at(track, 1.0), {0, -1});
  expect_vec_near(velocity_at(track, 1.2), {0, -1});    // last sample: the segment ending there
}

TEST(DatasetTrack, ASingleSampleTrackExistsOnlyAtItsInstantAndStandsStill) {
  const Track track = make_track(7, {{3.0, {1, 2}}});
  expect_vec_near(position_at(track, 3.0), {1, 2});
  expect_vec_near(velocity_at(track, 3.0), {0, 0});
  EXPECT_FALSE(position_at(track, 3.0 + 1e-9));
}

Dataset three_walkers() {
  return Dataset("hand", {make_track(30, {{2.0, {5, 5}}, {4.0, {5, 7}}}),
                          make_track(10, {{0.0, {0, 0}}, {1.0, {1, 0}}, {2.0, {1, -1}}}),
                          make_track(20, {{1.5, {-3, 2}}})});
}

TEST(Dataset, StoresTracksByIdWithSpanAndBoundingBox) {
  const Dataset set = three_walkers();
  EXPECT_EQ(set.name(), "hand");
  ASSERT_EQ(set.tracks().size(), 3U);
  EXPECT_EQ(set.tracks()[0].id, PedId{10});
  EXPECT_EQ(set.tracks()[1].id, PedId{20});
  EXPECT_EQ(set.tracks()[2].id, PedId{30});
  EXPECT_EQ(set.t_first_s(), 0.0);
  EXPECT_EQ(set.t_last_s(), 4.0);
  EXPECT_EQ(set.time_span_s(), 4.0);
  EXPECT_EQ(set.n_samples(), 6U);
  EXPECT_EQ(set.bbox().min, (Vec2{-3, -1}));
  EXPECT_EQ(set.bbox().max, (Vec2{5, 7}));
  ASSERT_NE(set.find(PedId{20}), nullptr);
  EXPECT_EQ(set.find(PedId{20})->samples.size(), 1U);
  EXPECT_EQ(set.find(PedId{21}), nullptr);
}

TEST(Dataset, ObserveReturnsThePedestriansPresentWithInterpolatedStateSortedById) {
  const Dataset set = three_walkers();
  const auto at_1_5 = set.observe(1.5);
  ASSERT_EQ(at_1_5.size(), 2U);
  EXPECT_EQ(at_1_5[0].id, PedId{10});
  EXPECT_EQ(at_1_5[0].position, (Vec2{1, -0.5}));
  EXPECT_EQ(at_1_5[0].velocity, (Vec2{0, -1}));
  EXPECT_EQ(at_1_5[1].id, PedId{20});
  EXPECT_EQ(at_1_5[1].velocity, (Vec2{0, 0}));
  const auto at_2 = set.observe(2.0);  // 10 ends and 30 begins
  ASSERT_EQ(at_2.size(), 2U);
  EXPECT_EQ(at_2[0].id, PedId{10});
  EXPECT_EQ(at_2[1].id, PedId{30});
  EXPECT_EQ(at_2[1].velocity, (Vec2{0, 1}));
  EXPECT_TRUE(set.observe(-0.1).empty());
  EXPECT_TRUE(set.observe(4.1).empty());
  EXPECT_TRUE(set.observe(std::numeric_limits<double>::quiet_NaN()).empty());
}

TEST(Dataset, RejectsBadTracksNamingTheSet) {
  const auto expect_error = [](std::vector<Track> tracks, const std::string& fragment) {
    try {
      (void)Dataset("my_set", std::move(tracks));
      ADD_FAILURE() << "no DatasetError for: " << fragment;
    } catch (const DatasetError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("my_set"), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expect_error({}, "no pedestrian track");
  expect_error({make_track(1, {})}, "no sample");
  expect_error({make_track(1, {{0, {0, 0}}}), make_track(1, {{1, {0, 0}}})}, "same id 1");
  expect_error({make_track(1, {{0, {0, 0}}, {0, {1, 0}}})}, "strictly increasing");
  expect_error({make_track(1, {{1, {0, 0}}, {0.5, {1, 0}}})}, "strictly increasing");
  expect_error({make_track(1, {{0, {0, std::nan("")}}})}, "not finite");
  expect_error({make_track(1, {{std::numeric_limits<double>::infinity(), {0, 0}}})}, "not finite");
}

/// A random crowd: tracks of 1..12 samples at irregular times, some sharing sample instants.
Dataset random_dataset(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> n_tracks(1, 40);
  std::uniform_int_distribution<int> n_samples(1, 12);
  std::uniform_real_distribution<double> start(0.0, 100.0);
  std::uniform_real_distribution<double> coord(-20.0, 20.0);
  std::uniform_int_distribution<int> step_tenths(1, 30);
  std::vector<Track> tracks;
  const int n = n_tracks(rng);
  for (int k = 0; k < n; ++k) {
    Track track{PedId{3 * k + 1}, {}};
    double t = std::round(start(rng) * 10.0) / 10.0;
    const int m = n_samples(rng);
    for (int j = 0; j < m; ++j) {
      track.samples.push_back({t, {coord(rng), coord(rng)}});
      t += 0.1 * step_tenths(rng);
    }
    tracks.push_back(std::move(track));
  }
  return Dataset("random", std::move(tracks));
}

std::string describe(const Dataset& set) {
  std::ostringstream out;
  out.precision(17);
  for (const Track& track : set.tracks()) {
    out << "track " << track.id.value << ":";
    for (const TrackSample& s : track.samples) out << " (" << s.t_s << ", " << s.position.x << ", " << s.position.y << ")";
    out << "\n";
  }
  return out.str();
}

TEST(Dataset, ObserveAgreesWithABruteForceScanOfEveryTrack) {
  std::mt19937_64 rng(test_seed());
  const std::uint64_t count = test_count();
  for (std::uint64_t trial = 0; trial < count; ++trial) {
    const Dataset set = random_dataset(rng);
    std::vector<double> queries = {set.t_first_s(), set.t_last_s(), set.t_first_s() - 1.0, set.t_last_s() + 1.0};
    for (const Track& track : set.tracks()) {
      queries.push_back(track.t_first_s());
      queries.push_back(track.t_last_s());
    }
    std::uniform_real_distribution<double> any(set.t_first_s() - 2.0, set.t_last_s() + 2.0);
    for (int q = 0; q < 50; ++q) queries.push_back(any(rng));
    std::vector<Pedestrian> fast;
    for (double t : queries) {
      set.observe(t, fast);
      std::vector<Pedestrian> slow;
      for (const Track& track : set.tracks()) {
        const auto p = position_at(track, t);
        const auto v = velocity_at(track, t);
        ASSERT_EQ(p.has_value(), v.has_value());
        if (p) slow.push_back({track.id, *p, *v});
      }
      ASSERT_EQ(fast.size(), slow.size()) << "seed " << test_seed() << " trial " << trial << " t = " << t << "\n"
                                          << describe(set);
      for (std::size_t i = 0; i < fast.size(); ++i) {
        ASSERT_EQ(fast[i].id, slow[i].id) << "trial " << trial << " t = " << t << "\n" << describe(set);
        ASSERT_EQ(fast[i].position, slow[i].position) << "trial " << trial << " t = " << t << "\n" << describe(set);
        ASSERT_EQ(fast[i].velocity, slow[i].velocity) << "trial " << trial << " t = " << t << "\n" << describe(set);
        ASSERT_TRUE(is_finite(fast[i].position) && is_finite(fast[i].velocity));
      }
    }
  }
}

TEST(DatasetWrapTime, IsTheIdentityOnTheRecordedSpan) {
  const Dataset set = three_walkers();  // [0, 4]
  for (double t : {0.0, 0.5, 2.0, 3.999, 4.0}) EXPECT_EQ(wrap_time(set, t), t);
}

TEST(DatasetWrapTime, ConcatenatesTheFirstFrameToTheLast) {
  const Dataset set("shifted", {make_track(1, {{10.0, {0, 0}}, {14.0, {4, 0}}})});  // [10, 14], period 4
  EXPECT_DOUBLE_EQ(wrap_time(set, 14.5), 10.5);
  EXPECT_DOUBLE_EQ(wrap_time(set, 18.0), 10.0);
  EXPECT_DOUBLE_EQ(wrap_time(set, 23.25), 11.25);
  EXPECT_DOUBLE_EQ(wrap_time(set, 9.0), 13.0);
  EXPECT_DOUBLE_EQ(wrap_time(set, -2.0), 10.0);
  EXPECT_DOUBLE_EQ(wrap_time(set, 1e6 + 10.5), 10.5);  // 1e6 is 250000 periods
  EXPECT_THROW((void)wrap_time(set, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(DatasetWrapTime, MapsEveryTimeIntoTheSpanAndIsPeriodic) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> start(-50.0, 50.0);
  std::uniform_real_distribution<double> span(0.1, 30.0);
  std::uniform_real_distribution<double> any(-1000.0, 1000.0);
  for (std::uint64_t trial = 0; trial < test_count(); ++trial) {
    const double t0 = start(rng);
    const double t1 = t0 + span(rng);
    const Dataset set("w", {make_track(1, {{t0, {0, 0}}, {t1, {1, 1}}})});
    const double t = any(rng);
    const double w = wrap_time(set, t);
    ASSERT_GE(w, t0) << "t0 " << t0 << " t1 " << t1 << " t " << t;
    ASSERT_LE(w, t1) << "t0 " << t0 << " t1 " << t1 << " t " << t;
    const double periods = (t - w) / (t1 - t0);
    ASSERT_NEAR(periods, std::round(periods), 1e-9) << "t0 " << t0 << " t1 " << t1 << " t " << t;
    ASSERT_FALSE(set.observe(w).empty()) << "t0 " << t0 << " t1 " << t1 << " t " << t;
  }
}

TEST(DatasetWrapTime, MapsEverythingToTheFirstInstantOfAZeroSpan) {
  const Dataset set("still", {make_track(1, {{5.0, {0, 0}}})});
  EXPECT_EQ(wrap_time(set, 123.0), 5.0);
  EXPECT_EQ(wrap_time(set, -3.0), 5.0);
}

TEST(DatasetResampleOnFrames, InterpolatesAtFramesThatAreMultiplesOfTheStepWithoutExtrapolating) {
  // Frames 3 .. 27 at 25 fps: the multiples of 10 inside are 10 and 20.
  const Dataset set("grid", {make_track(1, {{3 / 25.0, {0, 0}}, {27 / 25.0, {24, 48}}}),
                             make_track(2, {{31 / 25.0, {0, 0}}, {39 / 25.0, {1, 1}}}),   // holds no multiple
                             make_track(3, {{40 / 25.0, {1, 1}}, {60 / 25.0, {3, 1}}})});  // ends on multiples
  const Dataset grid = resample_on_frames(set, 25.0, 10);
  ASSERT_EQ(grid.tracks().size(), 2U);
  const Track& a = grid.tracks()[0];
  ASSERT_EQ(a.samples.size(), 2U);
  EXPECT_EQ(a.samples[0].t_s, 10 / 25.0);
  EXPECT_EQ(a.samples[1].t_s, 20 / 25.0);
  EXPECT_NEAR(a.samples[0].position.x, 7.0, interp_tol);
  EXPECT_NEAR(a.samples[0].position.y, 14.0, interp_tol);
  EXPECT_NEAR(a.samples[1].position.x, 17.0, interp_tol);
  const Track& c = grid.tracks()[1];
  EXPECT_EQ(c.id, PedId{3});
  ASSERT_EQ(c.samples.size(), 3U);
  EXPECT_EQ(c.samples[0].t_s, 40 / 25.0);
  EXPECT_EQ(c.samples[2].t_s, 60 / 25.0);
  EXPECT_NEAR(c.samples[1].position.x, 2.0, interp_tol);
  EXPECT_NEAR(c.samples[1].position.y, 1.0, interp_tol);
  EXPECT_THROW((void)resample_on_frames(set, 0.0, 10), std::invalid_argument);
  EXPECT_THROW((void)resample_on_frames(set, 25.0, 0), std::invalid_argument);
  const Dataset none("none", {make_track(1, {{1 / 25.0, {0, 0}}, {9 / 25.0, {1, 1}}})});
  EXPECT_THROW((void)resample_on_frames(none, 25.0, 10), DatasetError);
}

}  // namespace
}  // namespace dynchan
