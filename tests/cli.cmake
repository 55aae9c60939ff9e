# Under the sanitizers, a stock lua5.4 loading the instrumented module needs
# the ASan runtime preloaded.
set(SPROUT_PRELOAD "")
if(SPROUT_SANITIZE)
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE SPROUT_PRELOAD OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh
         $<TARGET_FILE:sprout_cli> ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:sprout_lua> "${SPROUT_PRELOAD}")
set_tests_properties(cli_errors PROPERTIES TIMEOUT 300)
# (the third argument: a sanitizer build, whose allocator is not glibc's malloc)
add_test(NAME cli_runs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_runs.sh $<TARGET_FILE:sprout_cli> ${PROJECT_SOURCE_DIR}
         $<IF:$<BOOL:${SPROUT_SANITIZE}>,sanitize,plain>)
set_tests_properties(cli_runs PROPERTIES TIMEOUT 120)
add_test(NAME cli_signals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/signals.sh $<TARGET_FILE:sprout_cli>)
set_tests_properties(cli_signals PROPERTIES TIMEOUT 300)

# The layout is the architecture: the Lua binding and the CLI include only
# the public header (and Lua's); lib/ is not on their include path either.
add_test(NAME layout_public_header_only COMMAND bash -c
  "! grep -nE '^#include \"' ${PROJECT_SOURCE_DIR}/lua/*.c | grep -vE '\"sprout(_lua)?.h\"'")
