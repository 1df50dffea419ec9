# The services' logic without DDS: the candidates service's Coordinator (planner stages
# wired to the dispatcher) and the ranker's Collector (results by (round, candidate),
# then the planner's final stages).
add_library(dtgrasp_pipeline
  coordinator.cpp
  collector.cpp
)
add_library(dtgrasp::pipeline ALIAS dtgrasp_pipeline)
target_include_directories(dtgrasp_pipeline PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_pipeline PUBLIC dtgrasp::planner dtgrasp::dispatch)
