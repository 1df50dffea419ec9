# sim_bench: evaluations per second per core, split approach / close / contacts / ε.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE dtgrasp::sim dtgrasp::objects dtgrasp::quality Threads::Threads)
