# Library types <-> DDS C samples, without DDS; and the same through a real Cyclone
# writer and reader on the loopback configuration (partitions included).
dtgrasp_add_test(NAME messages_test SOURCES messages_test.cpp
  LIBS dtgrasp::messages dtgrasp::objects)
dtgrasp_add_test(NAME messages_dds_test SOURCES messages_dds_test.cpp
  LIBS dtgrasp::messages DDS)
dtgrasp_add_test(NAME messages_environment_test SOURCES environment_test.cpp
  LIBS dtgrasp::messages dtgrasp::environment dtgrasp::objects)
