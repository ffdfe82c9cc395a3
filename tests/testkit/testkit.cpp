// SPDX-License-Identifier: MIT
#include "testkit/testkit.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace dynchan::testkit {

std::uint64_t test_seed(std::uint64_t fallback) {
  const char* s = std::getenv("DYNCHAN_TEST_SEED");
  return s != nullptr ? std::strtoull(s, nullptr, 10) : fallback;
}

int test_count(int fallback) {
  const char* s = std::getenv("DYNCHAN_TEST_COUNT");
  return s != nullptr ? std::atoi(s) : fallback;
}

std::uint64_t test_first() {
  const char* s = std::getenv("DYNCHAN_TEST_FIRST");
  return s != nullptr ? std::strtoull(s, nullptr, 10) : 0;
}

Scene static_comparison_crowd(std::uint64_t seed, int k) {
  CrowdSpec spec;
  spec.pedestrians = 4 + k % 22;
  spec.density_per_m2 = 0.02 + 0.01 * (k % 5);
  spec.speed_mps = 0.0;
  return random_crowd(spec, seed + 15485863u * static_cast<std::uint64_t>(k));
}

Scene moving_crowd(std::uint64_t seed, int k, int fewest) {
  CrowdSpec spec;
  spec.pedestrians = fewest + k % 30;
  spec.density_per_m2 = 0.04 + 0.02 * (k % 4);
  return random_crowd(spec, seed + 7919u * static_cast<std::uint64_t>(k));
}

std::string describe(const Scene& s) {
  std::ostringstream out;
  out << std::setprecision(17);
  const auto vec = [&](Vec2 v) { out << '[' << v.x << ", " << v.y << ']'; };
  out << "{\"robot\": {\"position\": ";
  vec(s.robot.position);
  out << ", \"heading\": " << s.robot.heading_rad << ", \"speed\": " << s.robot.speed_mps << "}, \"goal\": ";
  vec(s.goal);
  if (s.workspace) {
    out << ", \"workspace\": {\"min\": ";
    vec(s.workspace->min);
    out << ", \"max\": ";
    vec(s.workspace->max);
    out << '}';
  }
  out << ", \"pedestrians\": [";
  for (std::size_t i = 0; i < s.pedestrians.size(); ++i) {
    if (i > 0) out << ", ";
    out << "{\"id\": " << s.pedestrians[i].id.value << ", \"position\": ";
    vec(s.pedestrians[i].position);
    out << ", \"velocity\": ";
    vec(s.pedestrians[i].velocity);
    out << '}';
  }
  out << "]}";
  return out.str();
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace dynchan::testkit
