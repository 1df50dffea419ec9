# quality_bench: fast ε vs the qhull reference, side by side in one run.
add_executable(quality_bench quality_bench.cpp)
target_link_libraries(quality_bench PRIVATE dtgrasp::quality dtgrasp::math)
