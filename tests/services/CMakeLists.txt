# The peers added to the Cyclone configuration from DTGRASP_DDS_PEER_HOSTS (no DDS).
dtgrasp_add_test(NAME dds_config_test SOURCES dds_config_test.cpp LIBS dtgrasp::service)

# The pipeline as real processes (services from the build tree) on the loopback
# configuration, in a private network namespace when root.
dtgrasp_add_test(NAME pipeline_processes_test SOURCES pipeline_processes_test.cpp
  LIBS dtgrasp::messages dtgrasp::service dtgrasp::planner dtgrasp::environment dtgrasp::objects DDS)
add_dependencies(pipeline_processes_test dtgrasp-decomposer dtgrasp-candidates dtgrasp-sim-worker dtgrasp-ranker)
# Ten scenarios of real processes, about 4 minutes in all; the timeout only turns a
# hang into a failure.
set_tests_properties(pipeline_processes_test PROPERTIES TIMEOUT 1500)
add_dependencies(pipeline_processes_test submit_job dtgrasp)

# Two "hosts" (network namespaces joined by a veth pair) on config/cyclonedds-network.xml:
# workers on the far host are lost when its link goes down and rejoin when it comes up.
# Needs root (skipped otherwise).
dtgrasp_add_test(NAME two_hosts_test SOURCES two_hosts_test.cpp
  LIBS dtgrasp::messages dtgrasp::service dtgrasp::planner dtgrasp::objects DDS)
add_dependencies(two_hosts_test dtgrasp-decomposer dtgrasp-candidates dtgrasp-sim-worker dtgrasp-ranker)
