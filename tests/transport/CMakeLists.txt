# Round trips through a real Cyclone writer and reader, on the loopback configuration.
dtgrasp_add_test(NAME dds_roundtrip_test SOURCES dds_roundtrip_test.cpp
  LIBS dtgrasp::transport DDS)

# The same binary without the private network namespace (DTGRASP_NETNS=0): the path a
# non-root developer gets, loopback configuration only.
add_test(NAME dds_roundtrip_test_no_netns
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/with-loopback-dds $<TARGET_FILE:dds_roundtrip_test>)
set_tests_properties(dds_roundtrip_test_no_netns PROPERTIES
  ENVIRONMENT DTGRASP_NETNS=0 LABELS dds TIMEOUT 300)
