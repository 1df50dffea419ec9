# Tests mirror common/: tests/<area>/<unit>_test.cpp.
add_subdirectory(fixture)
add_subdirectory(geometry)
add_subdirectory(objects)
add_subdirectory(archive)
add_subdirectory(transport)
add_subdirectory(cli)
