# One library target per folder, in dependency order: a folder uses only those above it here.
add_subdirectory(math)
add_subdirectory(geometry)
add_subdirectory(objects)
add_subdirectory(archive)
add_subdirectory(transport)
