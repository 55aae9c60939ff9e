# A host project that builds sprout from its source tree as part of its own
# build (add_subdirectory; FetchContent does the same with a fetched tree):
#   cmake -S . -B build -DSPROUT_SOURCE=/path/to/sprout
cmake_minimum_required(VERSION 3.20)
project(sprout_host_subdirectory LANGUAGES C)
set(SPROUT_SOURCE "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "sprout's source tree")
add_subdirectory(${SPROUT_SOURCE} sprout)
add_executable(host ../c_host/host.c)
target_link_libraries(host PRIVATE sprout::sprout m)
