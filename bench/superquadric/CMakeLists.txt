# Superquadric fit and decomposition benchmarks; run by hand, not a test.
add_executable(superquadric_bench superquadric_bench.cpp)
target_link_libraries(superquadric_bench PRIVATE dtgrasp::superquadric dtgrasp::objects dtgrasp::geometry NLopt::nlopt)
