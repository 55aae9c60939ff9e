cmake_minimum_required(VERSION 3.20)
project(sprout VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
option(SPROUT_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(SPROUT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# For the CPU of the machine that builds: AVX2/FMA in the AMG kernels make
# the 13k-vertex elastic solve ~15% cheaper (bench/README.md section 1).
# Off by default, so that a plain CMake build (a package) runs on any
# x86-64; the Makefile's builds, which run where they are built, turn it on.
# Results differ from a portable build's in the last bits (FMA contraction),
# never by more than the solver tolerance.
option(SPROUT_NATIVE "Compile for this machine's CPU (-march=native)" OFF)
if(SPROUT_NATIVE)
  include(CheckCCompilerFlag)
  check_c_compiler_flag(-march=native SPROUT_HAVE_MARCH_NATIVE)
  if(SPROUT_HAVE_MARCH_NATIVE)
    add_compile_options(-march=native)
  else()
    message(WARNING "SPROUT_NATIVE: the compiler does not take -march=native; building portably")
  endif()
endif()

find_package(PkgConfig REQUIRED)
# Lua 5.4: the system's (pkg-config lua5.4), or the sources vendored in
# third_party/lua-5.4.4 when there is none or when asked for
# (-DSPROUT_BUNDLED_LUA=ON), so that a host with nothing but a C compiler,
# CHOLMOD and a BLAS can build sprout.
option(SPROUT_BUNDLED_LUA "Build Lua from third_party/ instead of using the system's" OFF)
if(NOT SPROUT_BUNDLED_LUA)
  pkg_check_modules(LUA IMPORTED_TARGET lua5.4)
  if(NOT LUA_FOUND)
    message(STATUS "no system Lua 5.4 (pkg-config lua5.4): building third_party/lua-5.4.4")
  endif()
endif()
if(SPROUT_BUNDLED_LUA OR NOT LUA_FOUND)
  file(GLOB SPROUT_LUA_SOURCES ${PROJECT_SOURCE_DIR}/third_party/lua-5.4.4/src/*.c)
  add_library(sprout_bundled_lua STATIC ${SPROUT_LUA_SOURCES})
  target_include_directories(sprout_bundled_lua SYSTEM PUBLIC ${PROJECT_SOURCE_DIR}/third_party/lua-5.4.4/src)
  target_compile_definitions(sprout_bundled_lua PUBLIC LUA_USE_LINUX)
  target_compile_options(sprout_bundled_lua PRIVATE -w)
  target_link_libraries(sprout_bundled_lua PUBLIC m ${CMAKE_DL_LIBS})
  set(SPROUT_LUA sprout_bundled_lua)
else()
  set(SPROUT_LUA PkgConfig::LUA)
endif()
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)
# pictures (lib/render.c): PNG encoding
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
include(${PROJECT_SOURCE_DIR}/cmake/FindCHOLMOD.cmake)
# Threads: OpenMP (gcc's libgomp) when available; results do not depend on
# the number of threads (lib/parallel.h). -DSPROUT_OPENMP=OFF builds serial.
option(SPROUT_OPENMP "Use OpenMP threads in assembly and the solvers" ON)
if(SPROUT_OPENMP)
  find_package(OpenMP COMPONENTS C)
endif()

include(GNUInstallDirs)

# ---- the engine: lib/ (one module per file), public contract in include/.
# Only the public API (sprout_*) is exported from the shared library
# (cmake/sprout.map); the internals (sp_*) stay inside it.
file(GLOB SPROUT_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/*.c)
add_library(sprout_obj OBJECT ${SPROUT_LIB_SOURCES})
target_include_directories(sprout_obj PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                      PRIVATE ${PROJECT_SOURCE_DIR}/lib ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(sprout_obj PRIVATE PkgConfig::PNG)
if(OpenMP_C_FOUND)
  target_link_libraries(sprout_obj PRIVATE OpenMP::OpenMP_C)
endif()
add_library(sprout SHARED $<TARGET_OBJECTS:sprout_obj>)
add_library(sprout_static STATIC $<TARGET_OBJECTS:sprout_obj>)
set_target_properties(sprout PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/sprout.map)
# nodelete: a host that dlcloses the library must not unmap the code its
# thread pools (OpenMP's, OpenBLAS's) are still waiting in
target_link_options(sprout PRIVATE "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/sprout.map"
                    "LINKER:-z,nodelete")
set_target_properties(sprout_static PROPERTIES OUTPUT_NAME sprout)
add_library(sprout::sprout ALIAS sprout)
add_library(sprout::sprout_static ALIAS sprout_static)
foreach(t sprout sprout_static)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
# the shared library hides its dependencies; the static one hands them on
target_link_libraries(sprout PRIVATE ${CHOLMOD_LIBRARIES} PkgConfig::OPENBLAS PkgConfig::PNG m)
target_link_libraries(sprout_static PUBLIC ${CHOLMOD_LIBRARIES} PkgConfig::OPENBLAS PkgConfig::PNG m)
if(OpenMP_C_FOUND)
  target_link_libraries(sprout PRIVATE OpenMP::OpenMP_C)
  target_link_libraries(sprout_static PUBLIC OpenMP::OpenMP_C)
endif()

# ---- the PETSc backend (solver=petsc), optional: cmake/petsc.cmake
option(SPROUT_PETSC "Build the PETSc/MPI solver backend (solver=petsc)" OFF)
if(SPROUT_PETSC)
  include(${PROJECT_SOURCE_DIR}/cmake/petsc.cmake)
endif()

# ---- the Lua binding: sees include/ only (lib/ is not on its include path)
add_subdirectory(lua)

include(${PROJECT_SOURCE_DIR}/cmake/install.cmake)

# Tests when sprout is the top project (not when a host adds it with
# add_subdirectory or FetchContent), or when asked for.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  option(SPROUT_TESTS "Build sprout's tests" ON)
else()
  option(SPROUT_TESTS "Build sprout's tests" OFF)
endif()
if(SPROUT_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # bench/spmv_bench.c, a benchmark of internals (lib/ on its include path)
  add_executable(spmv_bench bench/spmv_bench.c)
  target_include_directories(spmv_bench PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(spmv_bench PRIVATE sprout_static)
endif()
