find_package(benchmark REQUIRED)
add_executable(bench_plan bench_plan.cpp)
# CGAL is linked here only for the bare-triangulation floor the planner is compared with.
target_link_libraries(bench_plan PRIVATE dynchan::core CGAL::CGAL benchmark::benchmark)
# plan() alone, and the bare triangulation, for instruction counts under callgrind
# (scripts/count_plan_instructions.sh).
add_executable(plan_instructions plan_instructions.cpp)
target_link_libraries(plan_instructions PRIVATE dynchan::core CGAL::CGAL)
# The evasive manoeuvre (docs/performance.md, "Evasive manoeuvre").
add_executable(bench_evasion bench_evasion.cpp)
target_link_libraries(bench_evasion PRIVATE dynchan::planners benchmark::benchmark)
# The motion search as dc calls it (docs/performance.md, "The motion search").
add_executable(bench_motion_search bench_motion_search.cpp)
target_link_libraries(bench_motion_search PRIVATE dynchan::planners benchmark::benchmark)
# The speed planner along plan()'s path against the crowd's predictions (docs/performance.md).
add_executable(bench_speed_plan bench_speed_plan.cpp)
target_link_libraries(bench_speed_plan PRIVATE dynchan::core benchmark::benchmark)
