# Install rules (docs/api.md): one static library libfoldspace.a (target fs_foldspace; the name
# foldspace is the executable's) made of the engine's objects, the
# public headers under include/foldspace/ (engine/<sub>/fs_*.h as in the tree, shaders/fs_shared.h,
# the umbrella foldspace.h), a CMake package (find_package(foldspace) -> foldspace::foldspace) and
# a pkg-config file. The shaders are inside the library (SPIR-V embedded in fs_gpu), as in the build.
# Warnings-as-errors stay on the project's own targets: nothing here puts compile options on
# consumers.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(FS_INSTALL_SUBS base io math world image asset plot level import ref light gpu concat nav)
set(FS_INSTALL_OBJECTS "")
set(FS_INSTALL_HEADERS "")
foreach(sub ${FS_INSTALL_SUBS})
  if(TARGET fs_${sub})
    list(APPEND FS_INSTALL_OBJECTS $<TARGET_OBJECTS:fs_${sub}>)
    file(GLOB hdrs ${CMAKE_CURRENT_SOURCE_DIR}/engine/${sub}/fs_*.h)
    list(FILTER hdrs EXCLUDE REGEX "_local\\.h$")
    install(FILES ${hdrs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/foldspace/engine/${sub})
  endif()
endforeach()
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/shaders/fs_shared.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/foldspace/shaders)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/include/foldspace/foldspace.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/foldspace)

add_library(fs_foldspace STATIC ${FS_INSTALL_OBJECTS})
set_target_properties(fs_foldspace PROPERTIES LINKER_LANGUAGE CXX OUTPUT_NAME foldspace EXPORT_NAME foldspace)
# fs_gpu's objects need its generated SPIR-V headers built first
add_dependencies(fs_foldspace fs_gpu)
set(FS_INSTALL_INCS "")
foreach(sub ${FS_INSTALL_SUBS})
  list(APPEND FS_INSTALL_INCS "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/foldspace/engine/${sub}>")
endforeach()
target_include_directories(fs_foldspace INTERFACE "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>" ${FS_INSTALL_INCS}
                           "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/foldspace/shaders>")
target_compile_definitions(fs_foldspace INTERFACE FS_CONCAT_HAS_WORLD=1)
# What the engine's objects call: the static archive carries no dependencies of its own.
target_link_libraries(fs_foldspace INTERFACE
  "$<INSTALL_INTERFACE:Vulkan::Vulkan;OpenEXR::OpenEXRCore;TinyGLTF::TinyGLTF;Threads::Threads;jansson;qhull_r;stb;stdc++;m>")
install(TARGETS fs_foldspace EXPORT foldspaceTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT foldspaceTargets NAMESPACE foldspace:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/foldspace)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/foldspaceConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/foldspaceConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/foldspace)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/foldspaceConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/foldspaceConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/foldspaceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/foldspace)

set(FS_PC_CFLAGS "-I\${includedir}")
foreach(sub ${FS_INSTALL_SUBS})
  string(APPEND FS_PC_CFLAGS " -I\${includedir}/foldspace/engine/${sub}")
endforeach()
string(APPEND FS_PC_CFLAGS " -I\${includedir}/foldspace/shaders")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/foldspace.pc.in ${CMAKE_CURRENT_BINARY_DIR}/foldspace.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/foldspace.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The command-line tool too (its content paths point into the source tree it was built from).
if(TARGET foldspace)
  install(TARGETS foldspace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
