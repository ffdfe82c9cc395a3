// SPDX-License-Identifier: MIT
// Readers of the three trajectory formats (ETH/BIWI obsmat.txt, UCY annotation.vsp + H.txt,
// plain "time_s id x y" text) and load_dataset(), which picks one from the path.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "dynchan/datasets/datasets.hpp"
#include "dynchan/text.hpp"

namespace dynchan {

namespace fs = std::filesystem;

namespace {

/// One line of a text file: its 1-based number and its text without the line ending.
struct Line {
  std::size_t number = 0;
  std::string_view text;
};

/// A whole text file and its lines (CRLF or LF endings).
struct TextFile {
  std::string file;  // path as given, for messages
  std::string content;
  std::vector<Line> lines;

  [[noreturn]] void fail(std::optional<std::size_t> line, const std::string& message) const {
    throw DatasetError(file, line, message);
  }
};

constexpr std::string_view kUtf8ByteOrderMark = "\xEF\xBB\xBF";

/// Reads a whole text file (without its byte-order mark) and splits it into lines.
TextFile read_text_file(const fs::path& path) {
  TextFile f;
  f.file = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) f.fail(std::nullopt, "file not found");
  if (fs::is_directory(path, ec)) f.fail(std::nullopt, "is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) f.fail(std::nullopt, "cannot open the file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) f.fail(std::nullopt, "cannot read the file");
  f.content = buffer.str();
  // A UTF-8 byte-order mark, which some editors put at the start of a text file, is no data.
  if (f.content.starts_with(kUtf8ByteOrderMark)) f.content.erase(0, kUtf8ByteOrderMark.size());
  const std::string_view all = f.content;
  std::size_t start = 0;
  std::size_t number = 1;
  while (start < all.size()) {
    std::size_t end = all.find('\n', start);
    if (end == std::string_view::npos) end = all.size();
    std::string_view text = all.substr(start, end - start);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    f.lines.push_back({number++, text});
    start = end + 1;
  }
  return f;
}

std::string in_quotes(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out.push_back('\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

std::string number_text(double v) {
  std::ostringstream out;
  out.precision(12);
  out << v;
  return out.str();
}

/// Splits on spaces, tabs (and commas when asked).
std::vector<std::string_view> tokens(std::string_view text, bool commas = false) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  const auto is_sep = [&](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || (commas && c == ','); };
  while (i < text.size()) {
    while (i < text.size() && is_sep(text[i])) ++i;
    const std::size_t start = i;
    while (i < text.size() && !is_sep(text[i])) ++i;
    if (i > start) out.push_back(text.substr(start, i - start));
  }
  return out;
}

/// Parses a finite decimal number ("-1.5", "1.0000000e+00", "+3"); fails naming file and line.
double parse_number(const TextFile& f, const Line& line, std::string_view token, std::string_view what) {
  std::string_view s = token;
  if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) {
    f.fail(line.number, std::string(what) + " " + in_quotes(token) + " is out of range (not a finite number)");
  }
  if (ec != std::errc() || end != s.data() + s.size()) {
    f.fail(line.number, std::string(what) + ": " + in_quotes(token) + " is not a number");
  }
  if (!std::isfinite(v)) f.fail(line.number, std::string(what) + ": " + in_quotes(token) + " is not a finite number");
  return v;
}

/// Parses a number that must be a whole number (ids, frames, counts), written as "12" or "1.2e+01".
std::int64_t parse_integer(const TextFile& f, const Line& line, std::string_view token, std::string_view what) {
  const double v = parse_number(f, line, token, what);
  constexpr double limit = 9007199254740992.0;  // 2^53: every integer below is exact
  if (v != std::floor(v)) f.fail(line.number, std::string(what) + ": " + in_quotes(token) + " is not a whole number");
  if (std::abs(v) >= limit) {
    f.fail(line.number, std::string(what) + ": " + in_quotes(token) +
                            " is out of range (whole numbers are read exactly only below 2^53 = 9007199254740992)");
  }
  return static_cast<std::int64_t>(v);
}

/// Parses a pedestrian id: a whole number >= 0 (the planner gives its workspace anchors negative ids).
std::int64_t parse_id(const TextFile& f, const Line& line, std::string_view token) {
  const std::int64_t id = parse_integer(f, line, token, "pedestrian id");
  if (id < 0) {
    f.fail(line.number, "pedestrian id " + in_quotes(token) +
                            " is negative (negative ids are reserved for the planner's workspace anchors)");
  }
  return id;
}

/// One parsed observation before tracks are assembled.
struct Row {
  double t_s = 0.0;
  Vec2 position;
  std::size_t line = 0;
};

/// Sorts each pedestrian's rows by time, rejects two rows at the same time, and builds the set.
Dataset assemble(const TextFile& f, std::map<std::int64_t, std::vector<Row>> rows_by_id, std::string name) {
  if (rows_by_id.empty()) f.fail(std::nullopt, "no observation in the file (empty data set)");
  std::vector<Track> tracks;
  tracks.reserve(rows_by_id.size());
  for (auto& [id, rows] : rows_by_id) {
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.t_s < b.t_s; });
    Track track{PedId{id}, {}};
    track.samples.reserve(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (i > 0 && rows[i].t_s == rows[i - 1].t_s) {
        const std::size_t later = std::max(rows[i].line, rows[i - 1].line);
        const std::size_t earlier = std::min(rows[i].line, rows[i - 1].line);
        f.fail(later, "pedestrian " + std::to_string(id) + " is observed twice at time " + number_text(rows[i].t_s) +
                          " s (also at line " + std::to_string(earlier) + ")");
      }
      track.samples.push_back({rows[i].t_s, rows[i].position});
    }
    tracks.push_back(std::move(track));
  }
  return Dataset(std::move(name), std::move(tracks));
}

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// Name of the folder that holds `file`, e.g. "eth_univ" for "data/eth_univ/obsmat.txt".
std::string folder_name(const fs::path& file) {
  std::error_code ec;
  fs::path dir = fs::absolute(file, ec).lexically_normal().parent_path();
  return dir.filename().string();
}

void check_option_fps(double fps) {
  if (!std::isfinite(fps) || !(fps > 0.0)) {
    throw std::invalid_argument("video frame rate must be a finite number > 0, got " + number_text(fps));
  }
}

}  // namespace

// --- ETH/BIWI ------------------------------------------------------------------------------

Dataset read_biwi(const fs::path& obsmat, double fps, std::string name) {
  check_option_fps(fps);
  const TextFile f = read_text_file(obsmat);
  std::map<std::int64_t, std::vector<Row>> rows_by_id;
  for (const Line& line : f.lines) {
    const auto t = tokens(line.text);
    if (t.empty()) continue;
    if (t.size() != 8) {
      f.fail(line.number, "expected 8 numbers (frame id x z y v_x v_z v_y), found " + std::to_string(t.size()));
    }
    static constexpr std::string_view column_names[8] = {"frame", "id", "x", "z", "y", "v_x", "v_z", "v_y"};
    double v[8];
    for (std::size_t c = 0; c < 8; ++c) v[c] = parse_number(f, line, t[c], column_names[c]);
    const std::int64_t frame = parse_integer(f, line, t[0], "frame");
    const std::int64_t id = parse_id(f, line, t[1]);
    rows_by_id[id].push_back({static_cast<double>(frame) / fps, Vec2{v[2], v[4]}, line.number});
  }
  return assemble(f, std::move(rows_by_id), std::move(name));
}

// --- homography -----------------------------------------------------------------------------

Homography read_homography(const fs::path& file) {
  const TextFile f = read_text_file(file);
  Homography H;
  std::size_t row = 0;
  std::size_t last_line = 0;
  for (const Line& line : f.lines) {
    const auto t = tokens(line.text, true);
    if (t.empty()) continue;
    last_line = line.number;
    if (row == 3) f.fail(line.number, "a homography has 3 rows; found more");
    if (t.size() != 3) f.fail(line.number, "expected 3 numbers in a homography row, found " + std::to_string(t.size()));
    for (std::size_t c = 0; c < 3; ++c) H.h[row][c] = parse_number(f, line, t[c], "homography entry");
    ++row;
  }
  if (row != 3) {
    f.fail(last_line == 0 ? std::nullopt : std::optional<std::size_t>(last_line),
           "a homography has 3 rows of 3 numbers; found " + std::to_string(row) + " rows");
  }
  const auto& h = H.h;
  const double det = h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) -
                     h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0]) +
                     h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0]);
  double scale = 0.0;
  for (const auto& r : h) {
    for (double x : r) scale = std::max(scale, std::abs(x));
  }
  if (!(std::abs(det) > homography_det_rel_min * scale * scale * scale)) {
    f.fail(std::nullopt, "singular homography (det = " + number_text(det) + ")");
  }
  return H;
}

std::optional<Vec2> apply_homography(const Homography& H, Vec2 uv) {
  const auto& h = H.h;
  const double X = h[0][0] * uv.x + h[0][1] * uv.y + h[0][2];
  const double Y = h[1][0] * uv.x + h[1][1] * uv.y + h[1][2];
  const double W = h[2][0] * uv.x + h[2][1] * uv.y + h[2][2];
  const double scale = std::abs(h[2][0] * uv.x) + std::abs(h[2][1] * uv.y) + std::abs(h[2][2]);
  if (!(std::abs(W) > homography_w_rel_min * scale)) return std::nullopt;
  const Vec2 p{X / W, Y / W};
  if (!is_finite(p)) return std::nullopt;
  return p;
}

// --- UCY ------------------------------------------------------------------------------------

namespace {

/// A UCY .vsp file's splines, read one content line at a time (the comment, from " - " to the
/// end, and blank lines removed); every message names the line.
class UcySplines {
 public:
  UcySplines(const TextFile& f, const Homography& H) : f_(f), H_(H) {
    for (const Line& line : f.lines) {
      std::string_view text = line.text;
      const std::size_t dash = text.find(" - ");
      if (dash != std::string_view::npos) text = text.substr(0, dash);
      if (tokens(text).empty()) continue;
      content_.push_back({{line.number, text}, line.text});
    }
    last_line_ = f.lines.empty() ? 1 : f.lines.back().number;
  }

  /// The spline count, then each spline as one track (ids 1, 2, ...), then what may follow.
  std::vector<Track> read() {
    if (content_.empty()) f_.fail(std::nullopt, "empty file: no spline count (empty data set)");
    const std::int64_t n_splines = read_count("number of splines");
    std::vector<Track> tracks;
    tracks.reserve(static_cast<std::size_t>(std::min<std::int64_t>(n_splines, 1 << 20)));
    for (std::int64_t s = 1; s <= n_splines; ++s) {
      if (next_ == content_.size()) {
        f_.fail(last_line_, "the file ends after " + std::to_string(s - 1) + " splines; the header announces " +
                                std::to_string(n_splines));
      }
      tracks.push_back(read_spline(s));
    }
    check_after_splines(n_splines);
    return tracks;
  }

 private:
  struct Content {
    Line line;  // text without the comment
    std::string_view raw;
  };

  std::int64_t read_count(std::string_view what) {
    const Line& line = content_[next_].line;
    const auto t = tokens(line.text);
    if (t.size() != 1) {
      f_.fail(line.number, "expected the " + std::string(what) + " (one whole number), found " +
                               std::to_string(t.size()) + " fields: a count does not match the lines that follow");
    }
    const std::int64_t n = parse_integer(f_, line, t[0], what);
    if (n < 1) f_.fail(line.number, "the " + std::string(what) + " must be at least 1, found " + std::to_string(n));
    ++next_;
    return n;
  }

  // Spline s: its count of control points, then each as (u v frame gaze), frames increasing.
  Track read_spline(std::int64_t s) {
    const std::int64_t k = read_count("number of control points");
    Track track{PedId{s}, {}};
    std::int64_t previous_frame = 0;
    for (std::int64_t j = 0; j < k; ++j) {
      if (next_ == content_.size()) {
        f_.fail(last_line_, "the file ends inside spline " + std::to_string(s) + ": expected " + std::to_string(k) +
                                " control points, found " + std::to_string(j));
      }
      const Line& line = content_[next_++].line;
      const auto t = tokens(line.text);
      if (t.size() != 4) {
        f_.fail(line.number, "expected 4 numbers (u v frame gaze) for control point " + std::to_string(j + 1) + " of " +
                                 std::to_string(k) + " of spline " + std::to_string(s) + ", found " +
                                 std::to_string(t.size()));
      }
      const double u = parse_number(f_, line, t[0], "u");
      const double v = parse_number(f_, line, t[1], "v");
      const std::int64_t frame = parse_integer(f_, line, t[2], "frame");
      (void)parse_number(f_, line, t[3], "gaze");
      if (j > 0 && frame <= previous_frame) {
        f_.fail(line.number, "frame " + std::to_string(frame) + " is not after the previous frame " +
                                 std::to_string(previous_frame) + " of spline " + std::to_string(s));
      }
      previous_frame = frame;
      const auto p = apply_homography(H_, {u, v});
      if (!p) f_.fail(line.number, "the homography maps (u, v) = (" + number_text(u) + ", " + number_text(v) +
                                       ") to infinity (W = 0)");
      track.samples.push_back({static_cast<double>(frame) / ucy_fps, *p});
    }
    return track;
  }

  // Only an obstacle section (ucy_univ) may follow the splines; anything else means the
  // spline count does not match the file.
  void check_after_splines(std::int64_t n_splines) const {
    if (next_ == content_.size()) return;
    const Content& c = content_[next_];
    if (lowercase(std::string(c.raw)).find("obstacle") == std::string::npos) {
      f_.fail(c.line.number, "data after the " + std::to_string(n_splines) +
                                 " splines the header announces: the spline count does not match");
    }
  }

  const TextFile& f_;
  const Homography& H_;
  std::vector<Content> content_;
  std::size_t last_line_ = 1;
  std::size_t next_ = 0;
};

}  // namespace

Dataset read_ucy(const fs::path& vsp, const Homography& H, std::string name) {
  const TextFile f = read_text_file(vsp);
  return Dataset(std::move(name), UcySplines(f, H).read());
}

// --- plain text -----------------------------------------------------------------------------

Dataset read_text_tracks(const fs::path& file, std::string name) {
  const TextFile f = read_text_file(file);
  std::map<std::int64_t, std::vector<Row>> rows_by_id;
  for (const Line& line : f.lines) {
    std::string_view text = line.text;
    const std::size_t hash = text.find('#');
    if (hash != std::string_view::npos) text = text.substr(0, hash);
    const auto t = tokens(text, true);
    if (t.empty()) continue;
    if (t.size() != 4) f.fail(line.number, "expected 4 fields (time_s id x y), found " + std::to_string(t.size()));
    const double time = parse_number(f, line, t[0], "time");
    const std::int64_t id = parse_id(f, line, t[1]);
    const double x = parse_number(f, line, t[2], "x");
    const double y = parse_number(f, line, t[3], "y");
    rows_by_id[id].push_back({time, Vec2{x, y}, line.number});
  }
  return assemble(f, std::move(rows_by_id), std::move(name));
}

// --- load_dataset ---------------------------------------------------------------------------

fs::path find_dataset(const std::string& data, const std::string& data_dir) {
  std::error_code ec;
  if (fs::exists(data, ec)) return data;
  if (ec) throw DatasetNotFound("cannot look at data set '" + data + "': " + ec.message());
  if (!data_dir.empty()) {
    const fs::path under = fs::path(data_dir) / data;
    if (fs::exists(under, ec)) return under;
    if (ec) throw DatasetNotFound("cannot look for data set '" + data + "' under '" + data_dir + "': " + ec.message());
  }
  throw DatasetNotFound("no data set '" + data + "'" +
                        (data_dir.empty() ? std::string(" (set --data-dir or DYNCHAN_DATA to look it up by name)")
                                          : " here or under '" + data_dir + "'"));
}

Dataset load_dataset(const fs::path& path, DatasetFormat format) {
  LoadOptions options;
  options.format = format;
  return load_dataset(path, options);
}

DatasetFiles dataset_files(const fs::path& path, const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw DatasetError(path.string(), std::nullopt, "no such file or folder");
  DatasetFiles files{options.format, path, {}};
  DatasetFormat& format = files.format;
  fs::path& file = files.data;
  if (fs::is_directory(path, ec)) {
    if (format == DatasetFormat::auto_detect) {
      if (fs::exists(path / "obsmat.txt", ec)) {
        format = DatasetFormat::biwi;
      } else if (fs::exists(path / "annotation.vsp", ec)) {
        format = DatasetFormat::ucy;
      } else {
        throw DatasetError(path.string(), std::nullopt, "the folder holds neither obsmat.txt nor annotation.vsp");
      }
    }
    switch (format) {
      case DatasetFormat::biwi: file = path / "obsmat.txt"; break;
      case DatasetFormat::ucy: file = path / "annotation.vsp"; break;
      default: throw DatasetError(path.string(), std::nullopt, "the plain text format needs a file, not a folder");
    }
  } else if (format == DatasetFormat::auto_detect) {
    const std::string filename = lowercase(path.filename().string());
    if (filename == "obsmat.txt") {
      format = DatasetFormat::biwi;
    } else if (lowercase(path.extension().string()) == ".vsp") {
      format = DatasetFormat::ucy;
    } else {
      format = DatasetFormat::txt;
    }
  }
  if (options.homography) {
    files.homography = *options.homography;
  } else if (format == DatasetFormat::ucy) {
    files.homography = file.parent_path() / "H.txt";
  }
  return files;
}

namespace {

/// Refuses options that do not apply to the format, a file that is not regular or too large to
/// read whole, and a UCY set without its homography, each naming the file.
void check_load(const DatasetFiles& files, const LoadOptions& options) {
  const DatasetFormat format = files.format;
  const fs::path& file = files.data;
  if (options.fps && format != DatasetFormat::biwi) {
    throw DatasetError(file.string(), std::nullopt, "a frame rate applies only to ETH data (obsmat.txt), not to this " +
                                                        std::string(format == DatasetFormat::ucy ? "UCY" : "plain text") +
                                                        " data (UCY is always 25 fps; plain text is in seconds)");
  }
  // Every file is read whole: a device, a pipe or a file of gigabytes would use memory without bound.
  const fs::path h_file = files.homography.value_or(fs::path());
  for (const fs::path& f : {file, h_file}) {
    if (f.empty()) continue;
    std::error_code ec;
    const fs::file_status st = fs::status(f, ec);
    if (!fs::exists(st)) continue;  // the reader names what is missing
    if (!fs::is_regular_file(st)) throw DatasetError(f.string(), std::nullopt, "not a regular file");
    if (const auto size = fs::file_size(f, ec); !ec && size > kMaxDataFileBytes) {
      throw DatasetError(f.string(), std::nullopt, "larger than " + std::to_string(kMaxDataFileBytes >> 20) + " MiB");
    }
  }
  if (std::error_code ec; format == DatasetFormat::ucy && !options.homography && !fs::exists(h_file, ec)) {
    throw DatasetError(h_file.string(), std::nullopt, "file not found: UCY data (" + file.filename().string() +
                                                          ") is mapped to metres by the homography H.txt beside it, or by "
                                                          "the one given (--homography)");
  }
  if (options.homography && format != DatasetFormat::ucy) {
    throw DatasetError(file.string(), std::nullopt, "a homography applies only to UCY data (annotation.vsp), not to this " +
                                                        std::string(format == DatasetFormat::biwi ? "ETH obsmat" : "plain text") +
                                                        " data");
  }
}

/// The data set's name: the one given, else the file's stem (plain text) or its folder's name.
std::string dataset_name(const DatasetFiles& files, const LoadOptions& options) {
  const fs::path& file = files.data;
  std::string name;
  if (options.name) {
    name = *options.name;
  } else if (files.format == DatasetFormat::txt) {
    name = file.stem().string();
  } else {
    name = folder_name(file);
    if (name.empty()) name = file.stem().string();
  }
  return valid_utf8(name);  // it goes into JSON and SVG, which must be UTF-8, whatever the file system's bytes
}

/// An ETH set's video frame rate: the one given, else inferred from the folder's name.
double biwi_fps(const fs::path& file, const LoadOptions& options) {
  double fps = 0.0;
  if (options.fps) {
    fps = *options.fps;
  } else {
    // The frame rate is not in the file: the ETH sequences differ (seq_eth 15 fps, seq_hotel 25).
    const std::string folder = lowercase(folder_name(file));
    if (folder.find("eth_univ") != std::string::npos || folder.find("seq_eth") != std::string::npos) {
      fps = 15.0;
    } else if (folder.find("hotel") != std::string::npos) {
      fps = 25.0;
    } else {
      throw DatasetError(file.string(), std::nullopt,
                         "cannot infer the video frame rate from the folder name " + in_quotes(folder) +
                             " (eth_univ/seq_eth: 15 fps, *hotel*: 25 fps); give the frame rate (--fps)");
    }
  }
  return fps;
}

}  // namespace

Dataset load_dataset(const fs::path& path, const LoadOptions& options) {
  if (options.ucy_step_frames < 1) throw std::invalid_argument("LoadOptions::ucy_step_frames must be >= 1");
  if (options.fps) check_option_fps(*options.fps);
  const DatasetFiles files = dataset_files(path, options);
  check_load(files, options);
  std::string name = dataset_name(files, options);
  const fs::path& file = files.data;
  switch (files.format) {
    case DatasetFormat::biwi: return read_biwi(file, biwi_fps(file, options), std::move(name));
    case DatasetFormat::ucy: {
      Dataset set = read_ucy(file, read_homography(files.homography.value_or(fs::path())), std::move(name));
      if (options.ucy_sampling == UcySampling::frame_grid) return resample_on_frames(set, ucy_fps, options.ucy_step_frames);
      return set;
    }
    case DatasetFormat::txt:
    default: return read_text_tracks(file, std::move(name));
  }
}

}  // namespace dynchan
