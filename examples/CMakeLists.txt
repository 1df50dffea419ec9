# A C application of dtgrasp's topics: generated types and Cyclone's C API only.
add_executable(submit_job submit_job.c)
target_link_libraries(submit_job PRIVATE dtgrasp::idl CycloneDDS::ddsc)
set_target_properties(submit_job PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(submit_job PRIVATE -Wall -Wextra)
