// SPDX-License-Identifier: MIT
// Dataset: tracks, interpolation in time, the crowd at an instant, the cyclic timeline.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "dynchan/datasets/datasets.hpp"

namespace dynchan {

namespace {

std::string format_error(const std::string& file, std::optional<std::size_t> line, const std::string& message) {
  std::ostringstream out;
  out << file;
  if (line) out << ':' << *line;
  out << ": " << message;
  return out.str();
}

/// At most this many buckets in the time index of observe().
constexpr std::size_t max_time_buckets = 4096;

/// Index i of the segment [samples[i], samples[i + 1]] that brackets t, for a track with at least
/// two samples and first <= t <= last: the segment starting at t when t is a sample time, the last
/// segment when t is the last sample time.
std::size_t bracket(const std::vector<TrackSample>& samples, double t_s) {
  const auto it = std::upper_bound(samples.begin(), samples.end(), t_s,
                                   [](double t, const TrackSample& s) { return t < s.t_s; });
  const auto after = static_cast<std::size_t>(it - samples.begin());  // first sample later than t
  return std::min(after, samples.size() - 1) - 1;
}

bool inside(const Track& track, double t_s) {
  return !track.samples.empty() && t_s >= track.t_first_s() && t_s <= track.t_last_s();
}

/// Position and velocity of a track known to contain t (inside() is true).
Pedestrian interpolate(const Track& track, double t_s) {
  const auto& s = track.samples;
  if (s.size() == 1) return {track.id, s.front().position, Vec2{}};
  const std::size_t i = bracket(s, t_s);
  const TrackSample& a = s[i];
  const TrackSample& b = s[i + 1];
  const double dt = b.t_s - a.t_s;  // > 0: times strictly increase
  Vec2 p;
  if (t_s == a.t_s) {
    p = a.position;
  } else if (t_s == b.t_s) {
    p = b.position;
  } else {
    p = lerp(a.position, b.position, (t_s - a.t_s) / dt);
  }
  return {track.id, p, (b.position - a.position) / dt};
}

}  // namespace

DatasetError::DatasetError(std::string file, std::optional<std::size_t> line, const std::string& message)
    : std::runtime_error(format_error(file, line, message)), file_(std::move(file)), line_(line) {}

std::optional<Vec2> position_at(const Track& track, double t_s) {
  if (!std::isfinite(t_s) || !inside(track, t_s)) return std::nullopt;
  return interpolate(track, t_s).position;
}

std::optional<Vec2> velocity_at(const Track& track, double t_s) {
  if (!std::isfinite(t_s) || !inside(track, t_s)) return std::nullopt;
  return interpolate(track, t_s).velocity;
}

Dataset::Dataset(std::string name, std::vector<Track> tracks) : name_(std::move(name)), tracks_(std::move(tracks)) {
  if (tracks_.empty()) throw DatasetError(name_, std::nullopt, "the data set holds no pedestrian track");
  std::sort(tracks_.begin(), tracks_.end(), [](const Track& a, const Track& b) { return a.id < b.id; });
  for (std::size_t k = 0; k + 1 < tracks_.size(); ++k) {
    if (tracks_[k].id == tracks_[k + 1].id) {
      throw DatasetError(name_, std::nullopt, "two tracks have the same id " + std::to_string(tracks_[k].id.value));
    }
  }
  t_first_s_ = tracks_.front().samples.empty() ? 0.0 : tracks_.front().samples.front().t_s;
  t_last_s_ = t_first_s_;
  bool first = true;
  for (const Track& track : tracks_) {
    const std::string who = "track " + std::to_string(track.id.value);
    if (track.samples.empty()) throw DatasetError(name_, std::nullopt, who + " has no sample");
    for (std::size_t i = 0; i < track.samples.size(); ++i) {
      const TrackSample& s = track.samples[i];
      if (!std::isfinite(s.t_s) || !is_finite(s.position)) {
        throw DatasetError(name_, std::nullopt, who + ": sample " + std::to_string(i) + " is not finite");
      }
      if (i > 0 && !(s.t_s > track.samples[i - 1].t_s)) {
        throw DatasetError(name_, std::nullopt,
                           who + ": sample times are not strictly increasing at sample " + std::to_string(i));
      }
      if (first) {
        bbox_ = {s.position, s.position};
        first = false;
      }
      bbox_.min = {std::min(bbox_.min.x, s.position.x), std::min(bbox_.min.y, s.position.y)};
      bbox_.max = {std::max(bbox_.max.x, s.position.x), std::max(bbox_.max.y, s.position.y)};
    }
    t_first_s_ = std::min(t_first_s_, track.t_first_s());
    t_last_s_ = std::max(t_last_s_, track.t_last_s());
    n_samples_ += track.samples.size();
  }
  build_time_index();
}

void Dataset::build_time_index() {
  const double span = time_span_s();
  double total_duration = 0.0;
  for (const Track& track : tracks_) total_duration += track.t_last_s() - track.t_first_s();
  const double mean_duration = total_duration / static_cast<double>(tracks_.size());
  // Width >= mean duration / 4 keeps each track in about 4 + 2 buckets on average (lists hold
  // O(tracks) entries); width >= span / max_time_buckets bounds the number of buckets.
  bucket_width_s_ = std::max(span / static_cast<double>(max_time_buckets), mean_duration / 4.0);
  std::size_t n_buckets = 1;
  if (span > 0.0 && bucket_width_s_ > 0.0) {
    n_buckets = std::min(max_time_buckets + 1, static_cast<std::size_t>(std::floor(span / bucket_width_s_)) + 1);
  } else {
    bucket_width_s_ = 1.0;
  }
  const auto bucket_of = [&](double t) {
    const double b = std::floor((t - t_first_s_) / bucket_width_s_);
    if (!(b > 0.0)) return std::size_t{0};
    return std::min(n_buckets - 1, static_cast<std::size_t>(b));
  };
  bucket_begin_.assign(n_buckets + 1, 0);
  for (const Track& track : tracks_) {
    for (std::size_t b = bucket_of(track.t_first_s()); b <= bucket_of(track.t_last_s()); ++b) ++bucket_begin_[b + 1];
  }
  for (std::size_t b = 0; b < n_buckets; ++b) bucket_begin_[b + 1] += bucket_begin_[b];
  bucket_tracks_.assign(bucket_begin_.back(), 0);
  std::vector<std::size_t> fill(bucket_begin_.begin(), bucket_begin_.end() - 1);
  for (std::size_t k = 0; k < tracks_.size(); ++k) {  // in id order, so each list is sorted by id
    for (std::size_t b = bucket_of(tracks_[k].t_first_s()); b <= bucket_of(tracks_[k].t_last_s()); ++b) {
      bucket_tracks_[fill[b]++] = k;
    }
  }
}

const Track* Dataset::find(PedId id) const {
  const auto it = std::lower_bound(tracks_.begin(), tracks_.end(), id,
                                   [](const Track& track, PedId key) { return track.id < key; });
  return it != tracks_.end() && it->id == id ? &*it : nullptr;
}

std::vector<Pedestrian> Dataset::observe(double t_s) const {
  std::vector<Pedestrian> out;
  observe(t_s, out);
  return out;
}

void Dataset::observe(double t_s, std::vector<Pedestrian>& out) const {
  out.clear();
  if (!std::isfinite(t_s) || t_s < t_first_s_ || t_s > t_last_s_) return;
  // Same arithmetic as build_time_index(), so a track whose [first, last] holds t is listed in
  // t's bucket (floating subtraction and division are monotone).
  const std::size_t n_buckets = bucket_begin_.size() - 1;
  const double b = std::floor((t_s - t_first_s_) / bucket_width_s_);
  const std::size_t bucket = !(b > 0.0) ? 0 : std::min(n_buckets - 1, static_cast<std::size_t>(b));
  for (std::size_t k = bucket_begin_[bucket]; k < bucket_begin_[bucket + 1]; ++k) {
    const Track& track = tracks_[bucket_tracks_[k]];
    if (inside(track, t_s)) out.push_back(interpolate(track, t_s));
  }
}

double wrap_time(const Dataset& dataset, double t_s) {
  if (!std::isfinite(t_s)) throw std::invalid_argument("wrap_time: the time is not finite");
  const double t0 = dataset.t_first_s();
  const double t1 = dataset.t_last_s();
  if (t_s >= t0 && t_s <= t1) return t_s;
  const double period = t1 - t0;
  if (!(period > 0.0)) return t0;
  double r = std::fmod(t_s - t0, period);  // exact
  if (r < 0.0) r += period;
  if (!(r < period)) r = 0.0;  // r + period rounded up to period
  return std::min(t1, t0 + r);
}

Dataset resample_on_frames(const Dataset& dataset, double fps, int step_frames) {
  if (!std::isfinite(fps) || !(fps > 0.0)) throw std::invalid_argument("resample_on_frames: fps must be > 0");
  if (step_frames < 1) throw std::invalid_argument("resample_on_frames: step_frames must be >= 1");
  // Sample times come from integer frames divided by fps; this slack absorbs their rounding when
  // they are turned back into frame numbers.
  constexpr double frame_slack = 1e-6;
  constexpr double max_samples = 5e7;
  const double step = static_cast<double>(step_frames);
  double total = 0.0;
  for (const Track& track : dataset.tracks()) {
    total += std::floor(track.t_last_s() * fps / step + frame_slack) -
             std::ceil(track.t_first_s() * fps / step - frame_slack) + 1.0;
  }
  if (total > max_samples) throw std::invalid_argument("resample_on_frames: too many samples for this frame step");

  std::vector<Track> tracks;
  tracks.reserve(dataset.tracks().size());
  for (const Track& track : dataset.tracks()) {
    Track out{track.id, {}};
    const auto k_lo = static_cast<std::int64_t>(std::ceil(track.t_first_s() * fps / step - frame_slack));
    const auto k_hi = static_cast<std::int64_t>(std::floor(track.t_last_s() * fps / step + frame_slack));
    for (std::int64_t k = k_lo; k <= k_hi; ++k) {
      const double t = std::clamp(static_cast<double>(k * step_frames) / fps, track.t_first_s(), track.t_last_s());
      if (!out.samples.empty() && !(t > out.samples.back().t_s)) continue;
      out.samples.push_back({t, interpolate(track, t).position});
    }
    if (!out.samples.empty()) tracks.push_back(std::move(out));
  }
  if (tracks.empty()) {
    throw DatasetError(dataset.name(), std::nullopt, "no track holds a frame that is a multiple of " +
                                                         std::to_string(step_frames));
  }
  return Dataset(dataset.name(), std::move(tracks));
}

}  // namespace dynchan
