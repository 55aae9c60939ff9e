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
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)
# pictures (lib/render.c): PNG encoding
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
include(cmake/FindCHOLMOD.cmake)
# Threads: OpenMP (gcc's libgomp) when available; results do not depend on
# the number of threads (lib/parallel.h). -DSPROUT_OPENMP=OFF builds serial.
option(SPROUT_OPENMP "Use OpenMP threads in assembly and the solvers" ON)
if(SPROUT_OPENMP)
  find_package(OpenMP COMPONENTS C)
endif()

# ---- the engine: lib/ (one module per file), public contract in include/
file(GLOB SPROUT_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/*.c)
add_library(sprout_obj OBJECT ${SPROUT_LIB_SOURCES})
target_include_directories(sprout_obj PUBLIC ${CMAKE_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_SOURCE_DIR}/lib)
target_include_directories(sprout_obj PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(sprout_obj PRIVATE PkgConfig::PNG)
if(OpenMP_C_FOUND)
  target_link_libraries(sprout_obj PRIVATE OpenMP::OpenMP_C)
endif()
add_library(sprout SHARED $<TARGET_OBJECTS:sprout_obj>)
add_library(sprout_static STATIC $<TARGET_OBJECTS:sprout_obj>)
set_target_properties(sprout_static PROPERTIES OUTPUT_NAME sprout)
foreach(t sprout sprout_static)
  target_include_directories(${t} PUBLIC ${CMAKE_SOURCE_DIR}/include)
  target_link_libraries(${t} PUBLIC ${CHOLMOD_LIBRARIES} PkgConfig::OPENBLAS PkgConfig::PNG m)
  if(OpenMP_C_FOUND)
    target_link_libraries(${t} PUBLIC OpenMP::OpenMP_C)
  endif()
endforeach()

# ---- the Lua binding: sees include/ only (lib/ is not on its include path)
add_subdirectory(lua)

enable_testing()
add_subdirectory(tests)
