// SPDX-License-Identifier: MIT
// Recorded pedestrian trajectories (ETH/BIWI, UCY, plain text): tracks, interpolation in time,
// the crowd observed at an instant, and the readers of the three file formats.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/geometry.hpp"
#include "dynchan/scene.hpp"

namespace dynchan {

/// Bad or unreadable trajectory data. The message always names the file (or the data set) and,
/// when the problem is on one line, the line: "path/obsmat.txt:12: expected 8 numbers, found 7".
class DatasetError : public std::runtime_error {
 public:
  /// `line` is 1-based; std::nullopt when the problem concerns the whole file.
  DatasetError(std::string file, std::optional<std::size_t> line, const std::string& message);
  /// The file (or data set name) the problem is in.
  [[nodiscard]] const std::string& file() const { return file_; }
  /// The 1-based line, when the problem is on one line.
  [[nodiscard]] std::optional<std::size_t> line() const { return line_; }

 private:
  std::string file_;
  std::optional<std::size_t> line_;
};

/// One observation of a pedestrian.
struct TrackSample {
  double t_s = 0.0;  ///< Time (s), on the data set's own clock.
  Vec2 position;     ///< Position (m), world frame.
};

/// One pedestrian's trajectory: samples sorted by strictly increasing time.
struct Track {
  PedId id;                          ///< Identifier as given by the data.
  std::vector<TrackSample> samples;  ///< At least one sample, strictly increasing t_s.

  /// Time of the first sample (s). Precondition: samples not empty.
  [[nodiscard]] double t_first_s() const { return samples.front().t_s; }
  /// Time of the last sample (s). Precondition: samples not empty.
  [[nodiscard]] double t_last_s() const { return samples.back().t_s; }
};

/// Position at time t by linear interpolation between the two bracketing samples; std::nullopt
/// outside [first, last] sample time (no extrapolation) or when t is not finite.
[[nodiscard]] std::optional<Vec2> position_at(const Track& track, double t_s);

/// Velocity at time t (m/s): the difference of the two bracketing samples over their time
/// difference (the paper: "position differences between two consecutive frames divided by the
/// sampling period"). At an interior sample time the segment that starts there is used; at the
/// last sample, the one that ends there. A single-sample track has zero velocity at its instant.
/// std::nullopt outside [first, last] sample time or when t is not finite.
[[nodiscard]] std::optional<Vec2> velocity_at(const Track& track, double t_s);

/// A recorded crowd: a set of tracks with distinct ids, its time span and bounding box.
/// A value type (copyable, immutable after construction); the constructor checks the data.
class Dataset {
 public:
  /// Builds a data set from tracks in any order; they are stored sorted by id. Throws
  /// DatasetError (naming `name`) when there is no track, a track is empty, two tracks share an
  /// id, times are not strictly increasing within a track, or a value is not finite.
  Dataset(std::string name, std::vector<Track> tracks);

  /// Name of the set, e.g. "eth_univ".
  [[nodiscard]] const std::string& name() const { return name_; }
  /// The tracks, sorted by id.
  [[nodiscard]] const std::vector<Track>& tracks() const { return tracks_; }
  /// The track with this id, or nullptr.
  [[nodiscard]] const Track* find(PedId id) const;
  /// Time of the earliest sample (s).
  [[nodiscard]] double t_first_s() const { return t_first_s_; }
  /// Time of the latest sample (s).
  [[nodiscard]] double t_last_s() const { return t_last_s_; }
  /// t_last_s() - t_first_s() (s).
  [[nodiscard]] double time_span_s() const { return t_last_s_ - t_first_s_; }
  /// Smallest axis-aligned rectangle holding every sample (m): the paper's workspace.
  [[nodiscard]] const Workspace& bbox() const { return bbox_; }
  /// Total number of samples over all tracks.
  [[nodiscard]] std::size_t n_samples() const { return n_samples_; }

  /// The pedestrians present at time t (first sample <= t <= last sample), with interpolated
  /// position and velocity (position_at, velocity_at), sorted by id. Empty outside the span or
  /// when t is not finite. Cost: O(log n_buckets + tracks near t, each with a binary search).
  [[nodiscard]] std::vector<Pedestrian> observe(double t_s) const;
  /// Same, reusing `out`'s storage (cleared first), for replay loops at 10 Hz.
  void observe(double t_s, std::vector<Pedestrian>& out) const;

 private:
  void build_time_index();

  std::string name_;
  std::vector<Track> tracks_;
  double t_first_s_ = 0.0;
  double t_last_s_ = 0.0;
  Workspace bbox_;
  std::size_t n_samples_ = 0;
  // Time index for observe(): [t_first, t_last] cut into equal buckets; bucket b lists (sorted,
  // as indices into tracks_) the tracks whose [first, last] interval meets it. The width is
  // chosen so that the lists hold O(number of tracks) entries in total and at most
  // max_time_buckets buckets exist; a query scans one bucket and binary-searches each track.
  double bucket_width_s_ = 1.0;
  std::vector<std::size_t> bucket_begin_;  // size n_buckets + 1, offsets into bucket_tracks_
  std::vector<std::size_t> bucket_tracks_;
};

/// Maps any time onto the recorded timeline made cyclic ("the first frame is concatenated to the
/// last one"): t in [t_first, t_last] is returned unchanged, other times are shifted by a whole
/// number of periods (t_last - t_first) into [t_first, t_last). A set with a zero span maps every
/// t to t_first. Throws std::invalid_argument when t is not finite.
[[nodiscard]] double wrap_time(const Dataset& dataset, double t_s);

/// Resamples every track at the video frames f that are multiples of `step_frames`, at time
/// f / fps, within [first, last] sample time of the track (no extrapolation), by linear
/// interpolation. Tracks left without a sample are dropped. This is how the UCY samples of
/// stats.json were made (fps 25, step 10). Throws std::invalid_argument when fps <= 0 or
/// step_frames < 1, and DatasetError when no sample is left at all.
[[nodiscard]] Dataset resample_on_frames(const Dataset& dataset, double fps, int step_frames);

/// The file formats load_dataset() reads.
enum class DatasetFormat {
  auto_detect,  ///< From the path: obsmat.txt -> biwi, *.vsp -> ucy, other files -> txt.
  biwi,         ///< ETH/BIWI obsmat.txt (frame, id, x, z, y, vx, vz, vy), metres.
  ucy,          ///< UCY annotation.vsp splines in pixels, mapped by a homography H.txt.
  txt,          ///< Plain text: one "time_s id x y" per line, metres.
};

/// How UCY control points become track samples.
enum class UcySampling {
  control_points,  ///< The control points themselves (linear interpolation between them is exact).
  frame_grid,      ///< Interpolated at frames that are multiples of ucy_step_frames (stats.json).
};

/// Options of load_dataset(); every field has a working default.
struct LoadOptions {
  /// File format; auto_detect looks at the path.
  DatasetFormat format = DatasetFormat::auto_detect;
  /// Video frame rate of a BIWI obsmat.txt (frames/s). When unset it is inferred from the name of
  /// the folder holding the file: one containing "eth_univ" or "seq_eth" is 15, one containing
  /// "hotel" is 25; any other name is an error asking for this option. UCY is always 25. [> 0]
  std::optional<double> fps;
  /// UCY homography file; by default H.txt beside annotation.vsp. Given for another format: DatasetError.
  std::optional<std::filesystem::path> homography;
  /// How UCY samples are made.
  UcySampling ucy_sampling = UcySampling::control_points;
  /// Frame step of UcySampling::frame_grid (frames). [Limit: >= 1]
  int ucy_step_frames = 10;
  /// Name of the set; by default the folder name (for obsmat.txt, annotation.vsp) or file stem.
  std::optional<std::string> name;
};

/// Largest data file load_dataset() reads (bytes); it reads each file whole.
inline constexpr std::uintmax_t kMaxDataFileBytes = std::uintmax_t{256} << 20;

/// The files load_dataset() reads for a path and options.
struct DatasetFiles {
  DatasetFormat format = DatasetFormat::auto_detect;  ///< The format, detected (never auto_detect).
  std::filesystem::path data;                         ///< obsmat.txt, annotation.vsp or the text file.
  std::optional<std::filesystem::path> homography;    ///< The homography file, for UCY data (or when given).
};

/// Which files load_dataset(path, options) would read, without reading them. Throws DatasetError
/// when the path does not exist or a folder holds no data file of the format.
[[nodiscard]] DatasetFiles dataset_files(const std::filesystem::path& path, const LoadOptions& options = {});

/// No data set where one was named: neither the path nor the name under the data folder exists.
class DatasetNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where the data set `data` (a folder, a file, or a name under `data_dir`) is: `data` itself when
/// it exists, else data_dir/data. Throws DatasetNotFound naming both ("no data set 'x' here or
/// under 'dir'", with a hint when `data_dir` is empty), or when a path cannot be looked at.
[[nodiscard]] std::filesystem::path find_dataset(const std::string& data, const std::string& data_dir);

/// Loads a data set from a folder (holding obsmat.txt or annotation.vsp) or from a file.
/// Throws DatasetError naming the file and line for missing files and any bad data, for a file
/// that is not a regular file or is larger than kMaxDataFileBytes, and for a frame rate or a
/// homography given for a format that has none; std::invalid_argument for options out of range.
[[nodiscard]] Dataset load_dataset(const std::filesystem::path& path, const LoadOptions& options = {});
/// Same with only the format chosen.
[[nodiscard]] Dataset load_dataset(const std::filesystem::path& path, DatasetFormat format);

/// Reads an ETH/BIWI obsmat.txt: rows of 8 numbers (frame, id, x, z, y, v_x, v_z, v_y); the
/// ground position is (column 3, column 5), time = frame / fps. The file's velocities are not
/// used (velocity_at() differences the samples, as the paper does). Ids and frames must be
/// integers; a pedestrian may not appear twice in one frame.
[[nodiscard]] Dataset read_biwi(const std::filesystem::path& obsmat, double fps, std::string name);

/// A 3x3 homography H mapping (u, v, 1) to (X, Y, W); the point is (X / W, Y / W).
struct Homography {
  double h[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  ///< Row-major entries.
};

/// Reads a homography: 9 numbers, 3 per line. Throws DatasetError on a wrong count, a
/// non-finite entry or a singular matrix (|det| <= homography_det_rel_min * max|h_ij|^3).
[[nodiscard]] Homography read_homography(const std::filesystem::path& file);

/// Applies H to (u, v, 1); std::nullopt when W is (relatively) zero or the result is not finite.
[[nodiscard]] std::optional<Vec2> apply_homography(const Homography& H, Vec2 uv);

/// A homography whose |det| is at most this times max|h_ij|^3 is treated as singular.
inline constexpr double homography_det_rel_min = 1e-12;
/// A point whose |W| is at most this times |h31 u| + |h32 v| + |h33| is at infinity.
inline constexpr double homography_w_rel_min = 1e-12;

/// Reads a UCY annotation.vsp: "N - the number of splines", then per spline "K - Num of control
/// points" and K lines "u v frame gaze"; text from " - " to the end of a line is a comment.
/// Control points are mapped by H; time = frame / 25 (25 fps video); the pedestrian id is the
/// 1-based index of the spline. Frames must strictly increase within a spline. Reading stops after
/// N splines, where only an obstacle section (a line mentioning "obstacle") may follow.
[[nodiscard]] Dataset read_ucy(const std::filesystem::path& vsp, const Homography& H, std::string name);

/// Video frame rate of the UCY sequences (frames/s).
inline constexpr double ucy_fps = 25.0;

/// Reads plain text: one "time_s id x y" per line (metres), fields separated by whitespace
/// and/or commas, "#" starts a comment, blank lines are skipped; rows may come in any order.
[[nodiscard]] Dataset read_text_tracks(const std::filesystem::path& file, std::string name);

}  // namespace dynchan
