# The install tree: bin/focustool, the libraries, include/focus/, the shipped OCIO config under share/focus/, the
# CMake package (lib/cmake/focus: focus::focus, focus::cli) and lib/pkgconfig/focus.pc, focus-cli.pc. Every file
# finds what it needs relative to itself (RUNPATH $ORIGIN/…, the config from the library's folder, pkg-config's
# ${pcfiledir}), so the tree can be moved as a whole.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(FOCUS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/focus)

# RUNPATH $ORIGIN/<the way from `dir` to the library folder>, for a target installed in `dir` (a full path).
function(focus_install_rpath target dir)
  file(RELATIVE_PATH _to_libdir ${dir} ${CMAKE_INSTALL_FULL_LIBDIR})
  set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN/${_to_libdir}")
endfunction()

# A library of the package, exported as focus::<name>; a new one is one more call.
function(focus_install_library target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  focus_install_rpath(${target} ${CMAKE_INSTALL_FULL_LIBDIR})
  install(TARGETS ${target} EXPORT focusTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

focus_install_library(focus focus)
focus_install_library(focus_cli cli)

focus_install_rpath(focustool ${CMAKE_INSTALL_FULL_BINDIR})
install(TARGETS focustool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/focus DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The library looks for its config at <its folder>/FOCUS_DATADIR_FROM_LIBDIR/focus/configs (src/io/color.cpp).
install(FILES ${PROJECT_SOURCE_DIR}/configs/focus.ocio DESTINATION ${CMAKE_INSTALL_DATADIR}/focus/configs)
file(RELATIVE_PATH FOCUS_DATADIR_FROM_LIBDIR ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR})
set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/io/color.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             FOCUS_DATADIR_FROM_LIBDIR="${FOCUS_DATADIR_FROM_LIBDIR}")

install(EXPORT focusTargets NAMESPACE focus:: DESTINATION ${FOCUS_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/focusConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/focusConfig.cmake
                              INSTALL_DESTINATION ${FOCUS_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/focusConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/focusConfig.cmake ${PROJECT_BINARY_DIR}/cmake/focusConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FocusInterfaceDependencies.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FocusPackageQuirks.cmake
        DESTINATION ${FOCUS_INSTALL_CMAKEDIR})

# focus.pc (and focus-cli.pc, the command interface) name their folders from its own (${pcfiledir}), so it too holds wherever the tree is moved.
set(FOCUS_PKGCONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH FOCUS_PREFIX_FROM_PKGCONFIG_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" FOCUS_PREFIX_FROM_PKGCONFIG_DIR "${FOCUS_PREFIX_FROM_PKGCONFIG_DIR}")
file(RELATIVE_PATH FOCUS_PKGCONFIG_LIBDIR ${CMAKE_INSTALL_PREFIX} ${CMAKE_INSTALL_FULL_LIBDIR})
file(RELATIVE_PATH FOCUS_PKGCONFIG_INCLUDEDIR ${CMAKE_INSTALL_PREFIX} ${CMAKE_INSTALL_FULL_INCLUDEDIR})
foreach(package focus focus-cli)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/${package}.pc.in ${PROJECT_BINARY_DIR}/cmake/${package}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/cmake/${package}.pc DESTINATION ${FOCUS_PKGCONFIG_DIR})
endforeach()
