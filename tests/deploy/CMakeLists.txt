# The deployment files (compose.yaml, docker/Dockerfile, config/*.xml) checked statically:
# no container engine, no DDS. Runs the build tree's binaries with --help and
# `cmake --install` into a temporary prefix, so it needs them built.
find_package(yaml-cpp REQUIRED)
dtgrasp_add_test(NAME compose_test SOURCES compose_test.cpp LIBS yaml-cpp LABELS deploy)
target_compile_definitions(compose_test PRIVATE DTGRASP_CMAKE_COMMAND="${CMAKE_COMMAND}")
add_dependencies(compose_test dtgrasp dtgrasp-decomposer dtgrasp-candidates dtgrasp-sim-worker dtgrasp-ranker)
