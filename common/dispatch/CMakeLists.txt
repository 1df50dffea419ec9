# The distributed planner's work bookkeeping: rounds cut into batches, credit per worker,
# deadlines, lost workers, deduplicated results. Plain logic: no DDS, no threads, no clock.
add_library(dtgrasp_dispatch
  dispatcher.cpp
)
add_library(dtgrasp::dispatch ALIAS dtgrasp_dispatch)
target_include_directories(dtgrasp_dispatch PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_dispatch PRIVATE dtgrasp::math)
