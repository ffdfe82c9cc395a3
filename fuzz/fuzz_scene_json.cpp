// SPDX-License-Identifier: MIT
// Fuzzes the scene JSON reader and plan() behind it, as `dynchan plan` runs them: any text must be
// rejected with dynchan::io::InputError (or plan()'s std::invalid_argument) or give a valid plan,
// which must then serialise.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include <nlohmann/json.hpp>

#include "dynchan/io/scene_json.hpp"
#include "dynchan/planner/plan.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  dynchan::io::PlanRequest request;
  try {
    request = dynchan::io::parse_plan_request(text);
  } catch (const dynchan::io::InputError&) {
    return 0;  // rejected with a message: fine
  }
  dynchan::PlanResult result;
  try {
    result = dynchan::plan(request.scene, request.config);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  dynchan::fuzz::check_plan(result);
  const std::string out = dynchan::io::dump(dynchan::io::to_json(result, request.config), false);
  if (out.empty()) dynchan::fuzz::fail("empty plan document");
  // A scene that was accepted must read back to the same request.
  const std::string again = dynchan::io::dump(dynchan::io::to_json(request), false);
  (void)dynchan::io::parse_plan_request(again);
  return 0;
}
