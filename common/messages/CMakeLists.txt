# Conversion between the libraries' types and the DDS topic types (idl/*.idl).
add_library(dtgrasp_messages
  common.cpp
  environment.cpp
  job.cpp
  results.cpp
  tree.cpp
  work.cpp
)
add_library(dtgrasp::messages ALIAS dtgrasp_messages)
target_include_directories(dtgrasp_messages PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_messages
  PUBLIC dtgrasp::transport dtgrasp::pipeline dtgrasp::planner dtgrasp::sim dtgrasp::superquadric dtgrasp::geometry
         dtgrasp::hand dtgrasp::archive dtgrasp::environment dtgrasp::idl
  PRIVATE dtgrasp::cache)
