# Every tests/test_*.c is a ctest test of its own (linked statically, with
# lib/ on the include path so internals can be tested directly).
file(GLOB SPROUT_C_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${SPROUT_C_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/lib ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE sprout_static)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endforeach()

# Every tests/lua/*.lua is run by the sprout executable as a test script.
file(GLOB SPROUT_LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/*.lua)
foreach(src ${SPROUT_LUA_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME lua_${name} COMMAND $<TARGET_FILE:sprout_cli> script ${src}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(lua_${name} PROPERTIES TIMEOUT 900
    ENVIRONMENT "OPENBLAS_NUM_THREADS=1;SPROUT_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  # the full scene runs are the long tests: left out of the sanitizer pass
  # (make test-sanitize runs ctest -LE heavy), run in the normal one
  if(name MATCHES "scenes")
    set_tests_properties(lua_${name} PROPERTIES LABELS heavy)
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)
endif()

# Resuming stopped runs: the resumed series byte-identical to an
# uninterrupted one, and the refusals (docs/checkpoint.md).
add_test(NAME resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh
         $<TARGET_FILE:sprout_cli> ${CMAKE_SOURCE_DIR})
set_tests_properties(resume PROPERTIES TIMEOUT 900 ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
