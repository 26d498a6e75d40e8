# ilogmr::core — the ILO-GMR algorithm (paper section II).
include(GNUInstallDirs)
add_library(ilogmr_core STATIC
  options.cpp
  standardizer.cpp
  sample_store.cpp
  neighbor_index.cpp
  kernels.cpp
  gmm.cpp
  gmr.cpp
  local_model.cpp
  demonstrations.cpp
  model.cpp)
add_library(ilogmr::core ALIAS ilogmr_core)
set_target_properties(ilogmr_core PROPERTIES EXPORT_NAME core OUTPUT_NAME ilogmr_core)
# Users include only the public headers (ilogmr/model.hpp, ilogmr/options.hpp); the internal
# headers beside the sources are the library's own.
target_include_directories(ilogmr_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(ilogmr_core PUBLIC Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
ilogmr_target_defaults(ilogmr_core)
# Every search path must compute bit-identical distances (the kNN results are canonical):
# no contraction of a*b+c into FMAs that one path would get and another not.
target_compile_options(ilogmr_core PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

# The installed CMake package: `cmake --install <build> --prefix <dir>` puts the public headers in
# <dir>/include/ilogmr, the library in <dir>/lib and ilogmrConfig.cmake (+ version file, targets) in
# <dir>/lib/cmake/ilogmr; a consumer writes find_package(ilogmr CONFIG REQUIRED) and links
# ilogmr::core (tests/package_consumer/).
if(ILOGMR_NO_INSTALL_CORE)  # built inside the Python module's standalone build (src/python)
  return()
endif()
include(CMakePackageConfigHelpers)
set(ILOGMR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ilogmr)
install(TARGETS ilogmr_core EXPORT ilogmrTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT core
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT core)
install(FILES include/ilogmr/model.hpp include/ilogmr/options.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ilogmr COMPONENT core)
install(EXPORT ilogmrTargets NAMESPACE ilogmr:: FILE ilogmrTargets.cmake DESTINATION ${ILOGMR_CMAKE_DIR}
  COMPONENT core)
configure_package_config_file(ilogmrConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ilogmrConfig.cmake
  INSTALL_DESTINATION ${ILOGMR_CMAKE_DIR})
# 0.x: a minor release may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ilogmrConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ilogmrConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ilogmrConfigVersion.cmake
  DESTINATION ${ILOGMR_CMAKE_DIR} COMPONENT core)
