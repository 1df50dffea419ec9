# culling_bench: culling cost per candidate against simulation cost, and the candidates
# culled, on a table and in a bin.
add_executable(culling_bench culling_bench.cpp)
target_link_libraries(culling_bench PRIVATE dtgrasp::environment dtgrasp::planner dtgrasp::objects dtgrasp::superquadric)
