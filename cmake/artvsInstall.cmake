# Install rules and the CMake package (artvsConfig.cmake, artvsConfigVersion.cmake, artvsTargets.cmake).
include(CMakePackageConfigHelpers)

set(ARTVS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/artvs CACHE STRING "Where artvsConfig.cmake is installed")

install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/artvs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/artvs/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/artvs)
install(TARGETS artvs EXPORT artvsTargets)
install(EXPORT artvsTargets NAMESPACE artvs:: DESTINATION ${ARTVS_CMAKE_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/artvsConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/artvsConfig.cmake INSTALL_DESTINATION ${ARTVS_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/artvsConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/artvsConfig.cmake ${PROJECT_BINARY_DIR}/artvsConfigVersion.cmake
        DESTINATION ${ARTVS_CMAKE_DIR})
