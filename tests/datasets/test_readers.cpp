// SPDX-License-Identifier: MIT
// The readers: every figure of stats.json reproduced on the five ETH/UCY sets, the UCY transform,
// format detection, the plain text format, and a DatasetError naming file and line for bad data.
#include <gtest/gtest.h>

#include "testkit/testkit.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include "dynchan/datasets/datasets.hpp"

namespace dynchan {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// stats.json prints figures rounded to 6 decimals: a reproduced figure is within half a unit of
/// the last printed digit (plus a hair for the binary representation of the printed value).
constexpr double printed_precision_tol = 0.5e-6 + 1e-12;
/// Coordinates computed two ways (formula vs homography, or interpolation vs resampling), metres.
constexpr double coordinate_tol = 1e-9;

// --- where the data is ------------------------------------------------------------------------

/// The shared data folder: $DYNCHAN_DATA, else $DYNCHAN_SOURCE_DIR/../shared/datasets.
std::optional<fs::path> find_data_root(std::string& tried) {
  std::vector<fs::path> candidates;
  if (const char* d = std::getenv("DYNCHAN_DATA"); d != nullptr && *d != '\0') candidates.emplace_back(d);
  if (const char* s = std::getenv("DYNCHAN_SOURCE_DIR"); s != nullptr && *s != '\0') {
    candidates.push_back(fs::path(s) / ".." / "shared" / "datasets");
  }
  for (const fs::path& c : candidates) {
    tried.append(" ").append(c.string());
    std::error_code ec;
    if (fs::exists(c / "stats.json", ec)) return c;
  }
  return std::nullopt;
}

class DatasetSharedData : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tried;
    const auto found = find_data_root(tried);
    ASSERT_TRUE(found.has_value())
        << "the ETH/UCY data (README.md, stats.json and the five set folders) were not found; set DYNCHAN_DATA "
           "to the folder, or DYNCHAN_SOURCE_DIR so that ../shared/datasets exists. Tried:"
        << (tried.empty() ? std::string(" nothing (neither variable is set)") : tried);
    root = *found;
    std::ifstream in(root / "stats.json");
    ASSERT_TRUE(in) << "cannot open " << (root / "stats.json");
    stats = json::parse(in);
  }
  fs::path root;
  json stats;
};

// --- every figure of stats.json ------------------------------------------------------------------

struct Figures {
  double mean = 0.0;
  double std = 0.0;
  double max = 0.0;
  std::size_t n = 0;
};

Figures summarize(const std::vector<double>& values) {
  Figures f;
  f.n = values.size();
  for (double v : values) {
    f.mean += v;
    f.max = std::max(f.max, v);
  }
  f.mean /= static_cast<double>(values.size());
  for (double v : values) f.std += (v - f.mean) * (v - f.mean);
  f.std = std::sqrt(f.std / static_cast<double>(values.size()));  // population std
  return f;
}

void expect_printed(double got, const json& printed, const std::string& what) {
  EXPECT_NEAR(got, printed.get<double>(), printed_precision_tol) << what;
}

void expect_figures(const Figures& got, const json& printed, const std::string& what, const char* n_key) {
  expect_printed(got.mean, printed.at("mean"), what + ".mean");
  expect_printed(got.std, printed.at("std"), what + ".std");
  EXPECT_EQ(got.max, printed.at("max").get<double>()) << what << ".max";
  EXPECT_EQ(got.n, printed.at(n_key).get<std::size_t>()) << what << "." << n_key;
}

void expect_bbox(const Workspace& box, const json& printed, const std::string& what) {
  expect_printed(box.min.x, printed.at("x_min"), what + ".x_min");
  expect_printed(box.max.x, printed.at("x_max"), what + ".x_max");
  expect_printed(box.min.y, printed.at("y_min"), what + ".y_min");
  expect_printed(box.max.y, printed.at("y_max"), what + ".y_max");
}

bool is_ucy(const std::string& set) { return set.rfind("ucy_", 0) == 0; }

/// Loads a set the way stats.json made its samples (UCY on the 10-frame grid).
Dataset load_as_in_stats(const fs::path& folder, const std::string& set) {
  LoadOptions options;
  if (is_ucy(set)) options.ucy_sampling = UcySampling::frame_grid;
  return load_dataset(folder, options);
}

class DatasetStatsJson : public DatasetSharedData, public ::testing::WithParamInterface<std::string> {};

TEST_P(DatasetStatsJson, EveryFigureIsReproducedToThePrintedPrecision) {
  const std::string set_name = GetParam();
  const json& s = stats.at(set_name);
  const Dataset set = load_as_in_stats(root / set_name, set_name);
  EXPECT_EQ(set.name(), set_name);
  EXPECT_EQ(set.tracks().size(), s.at("n_pedestrians").get<std::size_t>());
  EXPECT_EQ(set.n_samples(), s.at("n_observations").get<std::size_t>());
  expect_printed(set.t_first_s(), s.at("t_first_s"), "t_first_s");
  expect_printed(set.t_last_s(), s.at("t_last_s"), "t_last_s");
  expect_printed(set.time_span_s(), s.at("time_span_s"), "time_span_s");
  expect_bbox(set.bbox(), s.at("bbox_m"), "bbox_m");

  // Rows per distinct sample instant.
  std::map<double, double> per_instant;
  for (const Track& track : set.tracks()) {
    for (const TrackSample& sample : track.samples) per_instant[sample.t_s] += 1.0;
  }
  std::vector<double> counts;
  for (const auto& [t, n] : per_instant) counts.push_back(n);
  expect_figures(summarize(counts), s.at("peds_per_annotated_frame"), "peds_per_annotated_frame", "n_frames");

  // Pedestrians present on the annotation grid, counted by observe() and by a plain scan.
  const double fps = s.at("video_fps").get<double>();
  const auto step = s.at("annotation_step_frames").get<long long>();
  const long long f_first = std::llround(set.t_first_s() * fps);
  const long long f_last = std::llround(set.t_last_s() * fps);
  std::vector<double> present;
  std::vector<Pedestrian> crowd;
  for (long long f = f_first; f <= f_last; f += step) {
    const double t = static_cast<double>(f) / fps;
    set.observe(t, crowd);
    std::size_t scanned = 0;
    for (const Track& track : set.tracks()) scanned += track.t_first_s() <= t && t <= track.t_last_s() ? 1 : 0;
    ASSERT_EQ(crowd.size(), scanned) << "frame " << f;
    for (const Pedestrian& p : crowd) ASSERT_TRUE(is_finite(p.position) && is_finite(p.velocity)) << "frame " << f;
    present.push_back(static_cast<double>(crowd.size()));
  }
  expect_figures(summarize(present), s.at("peds_present_on_grid"), "peds_present_on_grid", "n_grid_frames");

  if (s.contains("max_ped_id")) {
    EXPECT_EQ(set.tracks().back().id.value, s.at("max_ped_id").get<std::int64_t>());
  }
}

class DatasetUcyStatsJson : public DatasetStatsJson {};

TEST_P(DatasetUcyStatsJson, ControlPointsMatchTheirFiguresAndInterpolateToTheGridSamples) {
  const std::string set_name = GetParam();
  const json& s = stats.at(set_name);
  const Dataset control = load_dataset(root / set_name);  // control points as samples (default)
  EXPECT_EQ(control.tracks().size(), s.at("n_splines").get<std::size_t>());
  EXPECT_EQ(control.n_samples(), s.at("n_control_points").get<std::size_t>());
  EXPECT_EQ(std::llround(control.t_first_s() * ucy_fps), s.at("control_frames").at("first").get<long long>());
  EXPECT_EQ(std::llround(control.t_last_s() * ucy_fps), s.at("control_frames").at("last").get<long long>());
  expect_bbox(control.bbox(), s.at("bbox_control_points_m"), "bbox_control_points_m");
  // Linear interpolation of the control points gives the grid samples (what a replay sees).
  const Dataset grid = load_as_in_stats(root / set_name, set_name);
  for (const Track& track : grid.tracks()) {
    const Track* source = control.find(track.id);
    ASSERT_NE(source, nullptr) << "id " << track.id.value;
    for (const TrackSample& sample : track.samples) {
      const auto p = position_at(*source, sample.t_s);
      ASSERT_TRUE(p) << "id " << track.id.value << " t " << sample.t_s;
      ASSERT_NEAR(p->x, sample.position.x, coordinate_tol) << "id " << track.id.value << " t " << sample.t_s;
      ASSERT_NEAR(p->y, sample.position.y, coordinate_tol) << "id " << track.id.value << " t " << sample.t_s;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(FiveSets, DatasetStatsJson,
                         ::testing::Values("eth_univ", "eth_hotel", "ucy_univ", "ucy_zara01", "ucy_zara02"),
                         [](const auto& info) { return info.param; });
INSTANTIATE_TEST_SUITE_P(ThreeUcySets, DatasetUcyStatsJson, ::testing::Values("ucy_univ", "ucy_zara01", "ucy_zara02"),
                         [](const auto& info) { return info.param; });

TEST_F(DatasetSharedData, UcyHomographyIsTheReadmeAffineMap) {
  const auto expected = [](double u, double v) {
    return Vec2{0.02104651 * u + 7.57676355, 0.02386598 * v + 6.87340224};
  };
  for (const char* set : {"ucy_univ", "ucy_zara01", "ucy_zara02"}) {
    const Homography H = read_homography(root / set / "H.txt");
    for (const Vec2 uv : {Vec2{0, 0}, Vec2{279, -123}, Vec2{-360, 288}, Vec2{370, -298}}) {
      const auto p = apply_homography(H, uv);
      ASSERT_TRUE(p);
      EXPECT_NEAR(p->x, expected(uv.x, uv.y).x, coordinate_tol) << set << " u " << uv.x;
      EXPECT_NEAR(p->y, expected(uv.x, uv.y).y, coordinate_tol) << set << " v " << uv.y;
    }
  }
  // The first control point of ucy_zara01 is (u, v) = (279, -123) at frame 0.
  const Dataset zara = load_dataset(root / "ucy_zara01");
  const Track* first = zara.find(PedId{1});
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->samples.front().t_s, 0.0);
  EXPECT_NEAR(first->samples.front().position.x, expected(279, -123).x, coordinate_tol);
  EXPECT_NEAR(first->samples.front().position.y, expected(279, -123).y, coordinate_tol);
  ASSERT_EQ(first->samples.size(), 9U);
  EXPECT_EQ(first->samples.back().t_s, 265 / 25.0);
}

TEST_F(DatasetSharedData, EthPositionsAreColumnsThreeAndFiveAtFrameOverFps) {
  const Dataset univ = load_dataset(root / "eth_univ");
  const Track* one = univ.find(PedId{1});
  ASSERT_NE(one, nullptr);
  // First row of eth_univ/obsmat.txt: frame 780, id 1, x 8.4568443, z 0, y 3.5880664.
  EXPECT_EQ(one->samples.front().t_s, 780 / 15.0);
  EXPECT_EQ(one->samples.front().position, (Vec2{8.4568443, 3.5880664}));
  const Dataset hotel = load_dataset(root / "eth_hotel" / "obsmat.txt");
  EXPECT_EQ(hotel.name(), "eth_hotel");
  EXPECT_EQ(hotel.find(PedId{1})->samples.front().t_s, 1 / 25.0);
  EXPECT_EQ(hotel.find(PedId{1})->samples.front().position, (Vec2{1.3983781, -5.7433032}));
}

// --- small files written for the tests -----------------------------------------------------------

class DatasetFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    dir = fs::temp_directory_path() /
          ("dynchan_test_datasets_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path write(const fs::path& relative, const std::string& content) const {
    const fs::path p = dir / relative;
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << content;
    return p;
  }
  fs::path dir;
};

/// Expects a DatasetError that names `file` and, when given, `line` (also in the message), and
/// whose message contains `fragment`.
void expect_error(const std::function<void()>& action, const fs::path& file, std::optional<std::size_t> line,
                  const std::string& fragment) {
  try {
    action();
    ADD_FAILURE() << "no DatasetError; expected one containing '" << fragment << "'";
  } catch (const DatasetError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file.string()) << what;
    EXPECT_EQ(e.line(), line) << what;
    const std::string where = file.string() + (line ? ":" + std::to_string(*line) + ":" : std::string(":"));
    EXPECT_EQ(what.rfind(where, 0), 0U) << "message should start with '" << where << "': " << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << "message should contain '" << fragment << "': " << what;
  }
}

const std::string biwi_row_1 =
    "   7.8000000e+02   1.0000000e+00   8.4568443e+00   0.0000000e+00   3.5880664e+00   1.6717144e+00   "
    "0.0000000e+00   1.7629183e-01\r\n";
const std::string biwi_row_2 =
    "   7.8600000e+02   1.0000000e+00   9.1255301e+00   0.0000000e+00   3.6585832e+00   1.6628772e+00   "
    "0.0000000e+00   3.2672255e-01\r\n";

const std::string ucy_identity_h = "1 0 0\n0 1 0\n0 0 1\n";

const std::string ucy_two_splines =
    "2 - the number of splines\r\n"
    "2 - Num of control points\r\n"
    "0.000000 0.000000 0 90.000000 - (2D point, m_id)\r\n"
    "10.000000 -20.000000 20 90.000000 - (2D point, m_id)\r\n"
    "1 - Num of control points\r\n"
    "5.000000 5.000000 40 0.000000 - (2D point, m_id)\r\n";

TEST_F(DatasetFiles, BiwiFrameRateIsInferredFromTheFolderNameOrGiven) {
  const std::string rows = "1500 4 1.0 0 2.0 0 0 0\n";  // frame 1500
  const Dataset univ = load_dataset(write("eth_univ/obsmat.txt", rows).parent_path());
  EXPECT_EQ(univ.tracks().front().samples.front().t_s, 100.0);
  EXPECT_EQ(univ.name(), "eth_univ");
  const Dataset seq_eth = load_dataset(write("seq_eth/obsmat.txt", rows));
  EXPECT_EQ(seq_eth.tracks().front().samples.front().t_s, 100.0);
  const Dataset hotel = load_dataset(write("seq_hotel/obsmat.txt", rows));
  EXPECT_EQ(hotel.tracks().front().samples.front().t_s, 60.0);
  EXPECT_EQ(hotel.tracks().front().samples.front().position, (Vec2{1.0, 2.0}));
  const fs::path other = write("other/obsmat.txt", rows);
  expect_error([&] { (void)load_dataset(other); }, other, std::nullopt, "cannot infer the video frame rate");
  LoadOptions options;
  options.fps = 10.0;
  EXPECT_EQ(load_dataset(other, options).tracks().front().samples.front().t_s, 150.0);
  options.fps = -1.0;
  EXPECT_THROW((void)load_dataset(other, options), std::invalid_argument);
}

TEST_F(DatasetFiles, FormatIsDetectedFromTheFolderOrTheFileName) {
  write("u/annotation.vsp", ucy_two_splines);
  write("u/H.txt", ucy_identity_h);
  const Dataset ucy = load_dataset(dir / "u");
  EXPECT_EQ(ucy.name(), "u");
  ASSERT_EQ(ucy.tracks().size(), 2U);
  EXPECT_EQ(ucy.tracks()[0].id, PedId{1});
  EXPECT_EQ(ucy.tracks()[0].samples[1].position, (Vec2{10, -20}));
  EXPECT_EQ(ucy.tracks()[0].samples[1].t_s, 20 / 25.0);
  EXPECT_EQ(ucy.tracks()[1].id, PedId{2});
  write("v/crowd.vsp", ucy_two_splines);
  write("v/H.txt", ucy_identity_h);
  EXPECT_EQ(load_dataset(dir / "v" / "crowd.vsp").n_samples(), 3U);
  const fs::path txt = write("plain/walk.txt", "0 1 0 0\n1 1 1 0\n");
  const Dataset plain = load_dataset(txt);
  EXPECT_EQ(plain.name(), "walk");
  EXPECT_EQ(plain.n_samples(), 2U);
  // An explicit format overrides the file name.
  const fs::path disguised = write("eth_univ/obsmat.txt", "0 1 0 0\n1 1 1 0\n");
  EXPECT_EQ(load_dataset(disguised, DatasetFormat::txt).n_samples(), 2U);
  const fs::path empty_folder = dir / "nothing";
  fs::create_directories(empty_folder);
  expect_error([&] { (void)load_dataset(empty_folder); }, empty_folder, std::nullopt, "neither obsmat.txt");
  expect_error([&] { (void)load_dataset(dir / "plain", DatasetFormat::txt); }, dir / "plain", std::nullopt,
               "needs a file");
  expect_error([&] { (void)load_dataset(dir / "missing"); }, dir / "missing", std::nullopt, "no such file");
}

TEST_F(DatasetFiles, UcyUsesAnExplicitHomographyAndDividesByW) {
  write("u/annotation.vsp", ucy_two_splines);
  // W = 0.5 u + 1: (10, -20) -> W = 6, x = 10 / 6, y = -20 / 6.
  const fs::path h = write("elsewhere/perspective.txt", "1 0 0\n0 1 0\n0.5 0 1\n");
  LoadOptions options;
  options.homography = h;
  const Dataset set = load_dataset(dir / "u", options);
  const Vec2 p = set.tracks()[0].samples[1].position;
  EXPECT_NEAR(p.x, 10.0 / 6.0, coordinate_tol);
  EXPECT_NEAR(p.y, -20.0 / 6.0, coordinate_tol);
  // Without H.txt beside the file and without the option, the missing H.txt is named.
  expect_error([&] { (void)load_dataset(dir / "u"); }, dir / "u" / "H.txt", std::nullopt, "file not found");
}

TEST_F(DatasetFiles, UcyStopsAtTheObstacleSectionAfterTheSplines) {
  write("u/annotation.vsp", ucy_two_splines +
                                "7 - number of line obstacles\r\n"
                                "-360.000000 288.000000 -360.000000 -288.000000 1\r\n"
                                "10.000000 2 31 (radius, type, id)\r\n");
  write("u/H.txt", ucy_identity_h);
  EXPECT_EQ(load_dataset(dir / "u").tracks().size(), 2U);
}

TEST_F(DatasetFiles, UcyFrameGridSamplingMatchesResampling) {
  write("u/annotation.vsp", ucy_two_splines);
  write("u/H.txt", ucy_identity_h);
  LoadOptions options;
  options.ucy_sampling = UcySampling::frame_grid;
  const Dataset grid = load_dataset(dir / "u", options);
  ASSERT_EQ(grid.tracks().size(), 2U);
  ASSERT_EQ(grid.tracks()[0].samples.size(), 3U);  // frames 0, 10, 20
  EXPECT_NEAR(grid.tracks()[0].samples[1].position.x, 5.0, coordinate_tol);
  EXPECT_NEAR(grid.tracks()[0].samples[1].position.y, -10.0, coordinate_tol);
  EXPECT_EQ(grid.tracks()[1].samples.size(), 1U);  // frame 40
}

TEST_F(DatasetFiles, AByteOrderMarkAtTheStartOfAnyTextFileIsNotData) {
  const std::string bom = "\xEF\xBB\xBF";
  const auto same = [](const Dataset& a, const Dataset& b) {
    ASSERT_EQ(a.tracks().size(), b.tracks().size());
    for (std::size_t i = 0; i < a.tracks().size(); ++i) {
      ASSERT_EQ(a.tracks()[i].samples.size(), b.tracks()[i].samples.size());
      for (std::size_t k = 0; k < a.tracks()[i].samples.size(); ++k) {
        EXPECT_EQ(a.tracks()[i].samples[k].t_s, b.tracks()[i].samples[k].t_s);
        EXPECT_EQ(a.tracks()[i].samples[k].position, b.tracks()[i].samples[k].position);
      }
    }
  };
  const std::string text = "0.00 1 0 0\r\n1.00 1 1 0\r\n";
  same(load_dataset(write("bom/walk.txt", bom + text)), load_dataset(write("plain/walk.txt", text)));
  same(load_dataset(write("bom/eth_univ/obsmat.txt", bom + biwi_row_1 + biwi_row_2)),
       load_dataset(write("plain/eth_univ/obsmat.txt", biwi_row_1 + biwi_row_2)));
  write("bom/u/annotation.vsp", bom + ucy_two_splines);
  write("bom/u/H.txt", bom + "1 0 0\n0 1 0\n0.5 0 1\n");
  write("plain/u/annotation.vsp", ucy_two_splines);
  write("plain/u/H.txt", "1 0 0\n0 1 0\n0.5 0 1\n");
  same(load_dataset(dir / "bom" / "u"), load_dataset(dir / "plain" / "u"));
  // Only at the start: the same bytes inside a line are still bad data, named with the line.
  const fs::path inner = write("inner/walk.txt", "0.00 1 0 0\n" + bom + "1.00 1 1 0\n");
  expect_error([&] { (void)load_dataset(inner); }, inner, 2, "is not a number");
}

TEST_F(DatasetFiles, PlainTextAcceptsSpacesCommasCommentsAndAnyRowOrder) {
  const fs::path file = write("crowd.csv",
                              "# time_s, id, x, y\n"
                              "0.8,1,0.8,0.4\r\n"
                              "\n"
                              "0.0, 1, 0.0, 0.0   # start\n"
                              "   0.4\t1  0.4   0.0\n"
                              "0.2 0 5 5e0\n");
  const Dataset set = load_dataset(file);
  EXPECT_EQ(set.name(), "crowd");
  ASSERT_EQ(set.tracks().size(), 2U);
  EXPECT_EQ(set.tracks()[0].id, PedId{0});
  const Track& one = set.tracks()[1];
  ASSERT_EQ(one.samples.size(), 3U);
  EXPECT_EQ(one.samples[0].t_s, 0.0);
  EXPECT_EQ(one.samples[1].t_s, 0.4);
  EXPECT_EQ(one.samples[2].position, (Vec2{0.8, 0.4}));
  const auto v = velocity_at(one, 0.6);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->x, 1.0, coordinate_tol);
  EXPECT_NEAR(v->y, 1.0, coordinate_tol);
  EXPECT_EQ(set.observe(0.2).size(), 2U);
}

// --- bad data: a DatasetError naming the file and the line --------------------------------------

TEST_F(DatasetFiles, BiwiBadRowsNameTheFileAndLine) {
  const auto check = [&](const std::string& content, std::optional<std::size_t> line, const std::string& fragment) {
    const fs::path file = write("eth_univ/obsmat.txt", content);
    expect_error([&] { (void)load_dataset(file); }, file, line, fragment);
    expect_error([&] { (void)read_biwi(file, 15.0, "x"); }, file, line, fragment);
  };
  check(biwi_row_1 + "   7.86e+02   1.0e+00   9.12e+00   0.0e+00   3.65e+00   1.66e+00   0.0e+00\r\n", 2,
        "expected 8 numbers");
  check(biwi_row_1 + "786 1 9.1 0 abc 0 0 0\r\n", 2, "'abc' is not a number");
  check(biwi_row_1 + "786 1 9.1x 0 3 0 0 0\r\n", 2, "is not a number");
  check("786 1 nan 0 3 0 0 0\n", 1, "not a finite number");
  check("786 1 1 0 -inf 0 0 0\n", 1, "not a finite number");
  check(biwi_row_1 + "\r\n786 1 1e999 0 3 0 0 0\r\n", 3, "out of range");
  check(biwi_row_1 + biwi_row_2 + biwi_row_1, 3, "observed twice");
  check("786 1.5 1 0 3 0 0 0\n", 1, "pedestrian id");
  check("786.5 1 1 0 3 0 0 0\n", 1, "not a whole number");
  check("\r\n  \r\n", std::nullopt, "empty data set");
  const fs::path missing = dir / "eth_univ" / "none.txt";
  expect_error([&] { (void)read_biwi(missing, 15.0, "x"); }, missing, std::nullopt, "file not found");
}

TEST_F(DatasetFiles, UcyBadSplinesNameTheFileAndLine) {
  write("u/H.txt", ucy_identity_h);
  const auto check = [&](const std::string& content, std::optional<std::size_t> line, const std::string& fragment) {
    const fs::path file = write("u/annotation.vsp", content);
    expect_error([&] { (void)load_dataset(dir / "u"); }, file, line, fragment);
  };
  // A spline count K smaller than its points: the extra point is read where a count belongs.
  check("2 - n\r\n1 - K\r\n0 0 0 90\r\n10 10 20 90\r\n1 - K\r\n5 5 40 0\r\n", 4, "a count does not match");
  // A count larger than the points left in the file.
  check("1 - n\r\n3 - K\r\n0 0 0 90\r\n10 10 20 90\r\n", 4, "expected 3 control points, found 2");
  // More splines announced than present.
  check("3 - n\r\n1 - K\r\n0 0 0 90\r\n1 - K\r\n5 5 40 0\r\n", 5, "ends after 2 splines");
  // Fewer splines announced than present.
  check("1 - n\r\n1 - K\r\n0 0 0 90\r\n1 - K\r\n5 5 40 0\r\n", 4, "spline count does not match");
  check("1 - n\r\n2 - K\r\n0 0 20 90\r\n1 1 20 90\r\n", 4, "not after the previous frame 20");
  check("1 - n\r\n2 - K\r\n0 0 20 90\r\n1 1 10 90\r\n", 4, "not after the previous frame 20");
  check("1 - n\r\n1 - K\r\n0 zero 0 90\r\n", 3, "'zero' is not a number");
  check("1 - n\r\n1 - K\r\ninf 0 0 90\r\n", 3, "not a finite number");
  check("1 - n\r\n1 - K\r\n0 0 0\r\n", 3, "expected 4 numbers");
  check("1 - n\r\n1 - K\r\n0 0 0.5 90\r\n", 3, "not a whole number");
  check("0 - the number of splines\r\n", 1, "at least 1");
  check("1 - n\r\n0 - K\r\n", 2, "at least 1");
  check("", std::nullopt, "empty data set");
  // A point the homography sends to infinity: W = u + 1 vanishes at u = -1.
  write("u/H.txt", "1 0 0\n0 1 0\n1 0 1\n");
  check("1 - n\r\n2 - K\r\n0 0 0 90\r\n-1 3 10 90\r\n", 4, "to infinity");
}

TEST_F(DatasetFiles, BadHomographiesNameTheFile) {
  const auto check = [&](const std::string& content, std::optional<std::size_t> line, const std::string& fragment) {
    const fs::path file = write("H.txt", content);
    expect_error([&] { (void)read_homography(file); }, file, line, fragment);
  };
  check("1 2 3\n2 4 6\n0 0 1\n", std::nullopt, "singular homography");
  check("0 0 0\n0 0 0\n0 0 0\n", std::nullopt, "singular homography");
  check("1e-300 0 0\n0 1 0\n0 0 1\n", std::nullopt, "singular homography");
  check("1 0 0\n0 1 0\n", 2, "found 2 rows");
  check("1 0 0\n0 1\n0 0 1\n", 2, "expected 3 numbers");
  check("1 0 0\n0 1 0\n0 0 1\n0 0 1\n", 4, "found more");
  check("1 0 0\n0 nan 0\n0 0 1\n", 2, "not a finite number");
  check("", std::nullopt, "found 0 rows");
  expect_error([&] { (void)read_homography(dir / "absent.txt"); }, dir / "absent.txt", std::nullopt,
               "file not found");
}

TEST_F(DatasetFiles, PlainTextBadRowsNameTheFileAndLine) {
  const auto check = [&](const std::string& content, std::optional<std::size_t> line, const std::string& fragment) {
    const fs::path file = write("t.txt", content);
    expect_error([&] { (void)load_dataset(file); }, file, line, fragment);
    expect_error([&] { (void)read_text_tracks(file, "t"); }, file, line, fragment);
  };
  check("0 1 0 0\n0.4 1 0.4\n", 2, "expected 4 fields");
  check("0 1 0 0 7\n", 1, "expected 4 fields");
  check("# a\n0 1 NaN 0\n", 2, "not a finite number");
  check("0 1 0 0\n0.4 1 1 1\n0 1 2 2\n", 3, "observed twice at time 0 s (also at line 1)");
  check("0 1.25 0 0\n", 1, "not a whole number");
  check("0 1 0 0\n0.4 123456789012345678901 0 0\n", 2, "is out of range (whole numbers are read exactly only below 2^53");
  check("0 -9007199254740992 0 0\n", 1, "is out of range");
  check("0 4 0 0\n0.4 -2 1 1\n", 2, "pedestrian id '-2' is negative (negative ids are reserved for the planner's workspace anchors)");
  check("0 x 0 0\n", 1, "not a number");
  check("# only a comment\n\n", std::nullopt, "empty data set");
}

TEST_F(DatasetFiles, CorruptedFilesLoadOrThrowDatasetErrorButNeverCrashOrGiveNaN) {
  const std::uint64_t seed = testkit::test_seed();
  const auto count = static_cast<std::uint64_t>(testkit::test_count(200));
  std::mt19937_64 rng(seed);
  const std::string alphabet = "0123456789 .-+e,#\r\nnaif";
  write("u/H.txt", ucy_identity_h);
  const std::vector<std::pair<std::string, std::string>> originals = {
      {"u/annotation.vsp", ucy_two_splines},
      {"eth_univ/obsmat.txt", biwi_row_1 + biwi_row_2},
      {"t.txt", "0 1 0 0\n0.4 1 0.4 0\n0.2 2 1 1\n"}};
  for (std::uint64_t trial = 0; trial < count; ++trial) {
    for (const auto& [name, original] : originals) {
      std::string text = original;
      const int edits = std::uniform_int_distribution<int>(1, 4)(rng);
      for (int e = 0; e < edits && !text.empty(); ++e) {
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
        const char c = alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(rng)];
        switch (std::uniform_int_distribution<int>(0, 2)(rng)) {
          case 0: text.erase(at, 1); break;
          case 1: text.insert(at, 1, c); break;
          default: text[at] = c; break;
        }
      }
      const fs::path file = write(name, text);
      try {
        const Dataset set = load_dataset(file);
        for (const Track& track : set.tracks()) {
          for (const TrackSample& sample : track.samples) {
            ASSERT_TRUE(std::isfinite(sample.t_s) && is_finite(sample.position))
                << "seed " << seed << " trial " << trial << " file " << name << ":\n" << text;
          }
        }
        for (const Pedestrian& p : set.observe(set.t_first_s())) {
          ASSERT_TRUE(is_finite(p.position) && is_finite(p.velocity))
              << "seed " << seed << " trial " << trial << " file " << name << ":\n" << text;
        }
      } catch (const DatasetError& e) {
        ASSERT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace dynchan
