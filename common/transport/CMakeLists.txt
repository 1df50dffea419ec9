# RAII C++ wrappers over Cyclone DDS's C API, named QoS profiles, sample helpers.
add_library(dtgrasp_transport
  dds.cpp
  qos.cpp
  waitset.cpp
)
add_library(dtgrasp::transport ALIAS dtgrasp_transport)
target_include_directories(dtgrasp_transport PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_transport PUBLIC CycloneDDS::ddsc dtgrasp::idl)
