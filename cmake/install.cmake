# Install: the library (shared, with soname libsprout.so.0, and static),
# the header, the Lua module where lua5.4 finds it (lib/lua/5.4), the CLI,
# the docs and the models, in the GNUInstallDirs places; sprout.pc for
# pkg-config and an exported CMake package (find_package(sprout CONFIG)
# gives sprout::sprout and sprout::sprout_static).
include(CMakePackageConfigHelpers)

set(SPROUT_LUA_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/lua/5.4 CACHE STRING
    "where the Lua module is installed (under the prefix)")
set(SPROUT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sprout)

set(SPROUT_INSTALL_LIBS sprout sprout_static)
if(TARGET sprout_lua_embed)
  list(APPEND SPROUT_INSTALL_LIBS sprout_lua_embed)
endif()
install(TARGETS ${SPROUT_INSTALL_LIBS} EXPORT sproutTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/sprout.h ${PROJECT_SOURCE_DIR}/include/sprout_lua.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS sprout_lua LIBRARY DESTINATION ${SPROUT_LUA_MODULE_DIR})
install(TARGETS sprout_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sprout/models)

# The static library's dependencies travel with the exported targets; the
# package finds them again on the host (CHOLMOD has no CMake package on
# Debian 12, OpenBLAS and Lua have pkg-config files).
install(EXPORT sproutTargets NAMESPACE sprout:: DESTINATION ${SPROUT_CMAKE_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/cmake/FindCHOLMOD.cmake DESTINATION ${SPROUT_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sproutConfig.cmake.in
  ${PROJECT_BINARY_DIR}/sproutConfig.cmake INSTALL_DESTINATION ${SPROUT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sproutConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sproutConfig.cmake ${PROJECT_BINARY_DIR}/sproutConfigVersion.cmake
        DESTINATION ${SPROUT_CMAKE_DIR})

# pkg-config: Libs for the shared library; Libs.private and
# Requires.private for `pkg-config --static` (CHOLMOD, OpenBLAS, OpenMP, libm)
set(SPROUT_PC_LIBS_PRIVATE "")
foreach(l ${CHOLMOD_LIBRARIES})
  get_filename_component(n ${l} NAME_WE)
  string(REGEX REPLACE "^lib" "" n ${n})
  string(APPEND SPROUT_PC_LIBS_PRIVATE " -l${n}")
endforeach()
if(OpenMP_C_FOUND)
  string(APPEND SPROUT_PC_LIBS_PRIVATE " ${OpenMP_C_FLAGS}")
endif()
string(APPEND SPROUT_PC_LIBS_PRIVATE " -lm")
# from lib/pkgconfig (or lib/x86_64-linux-gnu/pkgconfig) back to the prefix
file(RELATIVE_PATH SPROUT_PC_UP /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${PROJECT_SOURCE_DIR}/cmake/sprout.pc.in ${PROJECT_BINARY_DIR}/sprout.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/sprout.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
