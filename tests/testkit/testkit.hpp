// SPDX-License-Identifier: MIT
// Helpers shared by the tests, written once: seeds and counts from the environment, portable
// random numbers, random crowds, and printing a failing input.
#pragma once

#include <cstdint>
#include <string>

#include "dynchan/random_scene.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::testkit {

/// DYNCHAN_TEST_SEED, or `fallback`.
std::uint64_t test_seed(std::uint64_t fallback = 20190520);
/// DYNCHAN_TEST_COUNT, or `fallback`.
int test_count(int fallback);

using dynchan::CrowdSpec;
using dynchan::Random;
using dynchan::random_crowd;

/// The scene as the JSON accepted by `dynchan plan`, for failure messages.
std::string describe(const Scene& scene);

}  // namespace dynchan::testkit
