// A parent project's use of one dynchan layer: when the gate between two pedestrians 4 m apart,
// closing in at 1 m/s, is at least 3 m wide.
#include <cstdio>
#include <string>

#include "dynchan/gates/gates.hpp"

int main() {
  const dynchan::FeasibleSet open = dynchan::gate_feasible_set({4.0, 0.0}, {-1.0, 0.0}, 3.0);
  std::printf("dynchan as a subproject: the gate is wide enough %s\n", dynchan::to_string(open).c_str());
  return open.contains(0.0) && !open.contains(2.0) ? 0 : 1;
}
