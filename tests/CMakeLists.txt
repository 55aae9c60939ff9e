# Every tests/test_*.c is a ctest test of its own (linked statically, with
# lib/ on the include path so internals can be tested directly).
file(GLOB SPROUT_C_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${SPROUT_C_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE sprout_static)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endforeach()
# test_api_misuse reads the public header, to fail when a function declared
# there has no misuse test
target_compile_definitions(test_api_misuse PRIVATE
  SPROUT_HEADER="${PROJECT_SOURCE_DIR}/include/sprout.h")

# Every tests/lua/*.lua is run by the sprout executable as a test script.
file(GLOB SPROUT_LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/*.lua)
foreach(src ${SPROUT_LUA_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME lua_${name} COMMAND $<TARGET_FILE:sprout_cli> script ${src}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(lua_${name} PROPERTIES TIMEOUT 900
    ENVIRONMENT "SPROUT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # the full scene runs are the long tests: left out of the sanitizer pass
  # (make test-sanitize runs ctest -LE heavy), run in the normal one
  if(name MATCHES "scenes")
    set_tests_properties(lua_${name} PROPERTIES LABELS heavy)
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)
endif()

# The REPL through a pseudo-terminal (tmux): editing, completion, history,
# Ctrl-C, printing, help, a model at hand; then piped input and lua5.4's flags.
add_test(NAME repl COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repl.sh $<TARGET_FILE:sprout_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(repl PROPERTIES TIMEOUT 180)

# Results do not depend on OMP_NUM_THREADS, OPENBLAS_NUM_THREADS or option
# threads, run from an environment that sets none of them.
add_test(NAME thread_determinism COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/thread_determinism.sh
         $<TARGET_FILE:sprout_cli> ${CMAKE_CURRENT_BINARY_DIR}/thread_determinism)
set_tests_properties(thread_determinism PROPERTIES TIMEOUT 600 LABELS heavy)

# Packaging: install into a temporary prefix, build and run the examples
# from it (tests/examples.sh).
add_test(NAME examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples.sh
         ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/examples)
set_tests_properties(examples PROPERTIES TIMEOUT 600 LABELS heavy)

# A build with the vendored Lua (third_party/lua-5.4.4), ignoring the system's.
add_test(NAME bundled_lua COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bundled_lua.sh
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bundled_lua)
set_tests_properties(bundled_lua PROPERTIES TIMEOUT 900 LABELS heavy)

# The .msh reader's regression corpus (tests/fuzz/corpus/msh, outcomes from
# the file names and fuzz/expect.txt), run through the fuzz target in every
# build, so under the sanitizers in `make test-sanitize`.
add_executable(fuzz_msh_corpus fuzz/run_corpus.c fuzz/fuzz_msh.c)
target_link_libraries(fuzz_msh_corpus PRIVATE sprout_static)
add_test(NAME fuzz_msh_corpus
         COMMAND fuzz_msh_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/msh
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/expect.txt)
set_tests_properties(fuzz_msh_corpus PROPERTIES TIMEOUT 120)

# The libFuzzer target (clang only): the library is compiled again with
# coverage instrumentation and the sanitizers, for this target alone.
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DSPROUT_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_msh
#   build-fuzz/tests/fuzz_msh -max_total_time=180 NEW_DIR tests/fuzz/corpus/msh
option(SPROUT_FUZZ "Build the libFuzzer target fuzz_msh (needs clang)" OFF)
if(SPROUT_FUZZ)
  if(CMAKE_C_COMPILER_ID MATCHES "Clang")
    set(SPROUT_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
    add_library(sprout_fuzzlib STATIC ${SPROUT_LIB_SOURCES})
    target_compile_options(sprout_fuzzlib PRIVATE ${SPROUT_FUZZ_FLAGS})
    target_include_directories(sprout_fuzzlib PUBLIC ${PROJECT_SOURCE_DIR}/include
                               PRIVATE ${PROJECT_SOURCE_DIR}/lib ${CHOLMOD_INCLUDE_DIR})
    target_link_libraries(sprout_fuzzlib PUBLIC ${CHOLMOD_LIBRARIES} PkgConfig::OPENBLAS PkgConfig::PNG m)
    if(OpenMP_C_FOUND)
      target_link_libraries(sprout_fuzzlib PUBLIC OpenMP::OpenMP_C)
    endif()
    add_executable(fuzz_msh fuzz/fuzz_msh.c)
    target_compile_options(fuzz_msh PRIVATE -fsanitize=fuzzer,address,undefined -g)
    target_link_options(fuzz_msh PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_msh PRIVATE sprout_fuzzlib)
  else()
    message(WARNING "SPROUT_FUZZ needs clang (CMAKE_C_COMPILER_ID is ${CMAKE_C_COMPILER_ID}): fuzz_msh not built")
  endif()
endif()

# Resuming stopped runs: the resumed series byte-identical to an
# uninterrupted one, and the refusals (docs/checkpoint.md).
add_test(NAME resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh
         $<TARGET_FILE:sprout_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(resume PROPERTIES TIMEOUT 900)

# A run that fills a small disk stops cleanly and resumes once there is
# room (needs root to mount a tmpfs: skipped, not passed, without it).
add_test(NAME full_disk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/full_disk.sh $<TARGET_FILE:sprout_cli>)
set_tests_properties(full_disk PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# Scene fidelity: each shipped model is run with `sprout run` and its last
# stage measured against the paper's figure, in the Python standard library
# only (tests/scenes/vtu.py reads the .vtu; no sprout code): check_fig16.py
# the sheets, the cylinder, the leaves, the outgrowth and the egg (fig13c
# kper, fig16e-k, fig17, fig10d-f), check_fig13.py fig13 (but fig13c kper),
# check_basic.py fig06, fig08, fig09a-b, fig10a-c, fig12, fig15.
# python3 is one of the test packages (.ci/deps.sh): without it the
# configuration fails rather than leaving these checks out. -B: no
# bytecode written into the source tree.
find_program(SPROUT_PYTHON3 python3 REQUIRED)
foreach(check fig16 fig13 basic)
  add_test(NAME scenes_${check} COMMAND ${SPROUT_PYTHON3} -B ${CMAKE_CURRENT_SOURCE_DIR}/scenes/check_${check}.py
           $<TARGET_FILE:sprout_cli> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scenes_${check})
  set_tests_properties(scenes_${check} PROPERTIES TIMEOUT 900 LABELS heavy)
endforeach()

# The PETSc backend (solver=petsc): its MPI runs in a build with
# -DSPROUT_PETSC=ON, the refusal without (tests/petsc/petsc.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/petsc/petsc.cmake)

# The executable's signal handling across lua_close (tests/lua_signals.c):
# linked with the Lua binding's objects, whose private handler it drives.
add_executable(lua_signals lua_signals.c $<TARGET_OBJECTS:sprout_lua_obj>)
target_include_directories(lua_signals PRIVATE ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lua_signals PRIVATE sprout_static ${SPROUT_LUA})
add_test(NAME lua_signals_close COMMAND lua_signals)
set_tests_properties(lua_signals_close PROPERTIES TIMEOUT 60)
