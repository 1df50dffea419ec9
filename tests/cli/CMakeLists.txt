dtgrasp_add_test(NAME cli_test SOURCES cli_test.cpp LIBS dtgrasp::geometry dtgrasp::objects dtgrasp::archive dtgrasp::cache)
target_compile_definitions(cli_test PRIVATE DTGRASP_CLI="$<TARGET_FILE:dtgrasp>")
add_dependencies(cli_test dtgrasp)
# The pipeline commands' views and `up`'s restart policy, without DDS or processes.
dtgrasp_add_test(NAME cli_views_test SOURCES views_test.cpp LIBS dtgrasp_cli_views)
# The pipeline commands over DDS: errors with no pipeline, and `dtgrasp up` + `submit`.
dtgrasp_add_test(NAME cli_dds_test SOURCES cli_dds_test.cpp LIBS dtgrasp::archive DDS)
target_compile_definitions(cli_dds_test PRIVATE DTGRASP_CLI="$<TARGET_FILE:dtgrasp>")
add_dependencies(cli_dds_test dtgrasp dtgrasp-decomposer dtgrasp-candidates dtgrasp-sim-worker dtgrasp-ranker)
