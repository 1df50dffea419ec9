# Interface definitions: the DDS wire types (IDL -> C by Cyclone's idlc) and the on-disk
# format (protobuf -> C++ by protoc). Each is compiled once, here, into one library.

# --- DDS types: dtgrasp_idl (dtgrasp::idl) ------------------------------------------------
# One IDL file per topic family; dtgrasp.idl includes them all. idlc compiles each file
# on its own into <name>.c and <name>.h, turning each `#include "x.idl"` into
# `#include "x.h"` (the included file's types are not generated again), so every file is
# listed here and each type is compiled once, in its own file's .c.
# idlc_generate makes an INTERFACE library whose *sources* are the generated .c files:
# every target linking it, directly or through another library, would compile its own
# copy of the type descriptors. So the generation target gets a private name and
# dtgrasp_idl is a static library that compiles the generated C exactly once (as C:
# it cannot be compiled as C++). Consumers include "dtgrasp.h".
set(dtgrasp_idl_files common.idl environment.idl job.idl tree.idl work.idl results.idl dtgrasp.idl)
idlc_generate(TARGET dtgrasp_idl_generated FILES ${dtgrasp_idl_files}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}
  WARNINGS no-implicit-extensibility)
get_target_property(dtgrasp_idl_sources dtgrasp_idl_generated INTERFACE_SOURCES)
add_library(dtgrasp_idl STATIC ${dtgrasp_idl_sources})
add_library(dtgrasp::idl ALIAS dtgrasp_idl)
add_dependencies(dtgrasp_idl dtgrasp_idl_generated_generate)
target_include_directories(dtgrasp_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dtgrasp_idl PUBLIC CycloneDDS::ddsc)

# --- on-disk format: dtgrasp_archive_proto (dtgrasp::archive_proto) -----------------------
# Consumers include "archive.pb.h"; namespace dtgrasp::archive.
add_library(dtgrasp_archive_proto STATIC archive.proto)
add_library(dtgrasp::archive_proto ALIAS dtgrasp_archive_proto)
protobuf_generate(TARGET dtgrasp_archive_proto LANGUAGE cpp)
# SYSTEM: protoc's generated code is not ours to keep clean under our warning flags.
target_include_directories(dtgrasp_archive_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dtgrasp_archive_proto PUBLIC protobuf::libprotobuf)
