# The Python module `ilogmr` (pybind11 bindings of ilogmr::core), see README.md.
# Built two ways from this file:
#  - by the project's build (add_subdirectory from the top level): build/python/ilogmr*.so, used by
#    the tests with PYTHONPATH=build/python, always the current core;
#  - standalone by `pip install src/python` (scikit-build-core, pyproject.toml): builds the core from
#    ../ilogmr and installs the module into the venv (tools/setup does it).
cmake_minimum_required(VERSION 3.25)
if(NOT PROJECT_NAME)
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/../../CMakeLists.txt ilogmr_project_line REGEX "^project\\(ilogmr VERSION")
  string(REGEX MATCH "VERSION ([0-9.]+)" _ "${ilogmr_project_line}")
  project(ilogmr_python VERSION ${CMAKE_MATCH_1} LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(nanoflann REQUIRED)
  find_package(Threads REQUIRED)
  function(ilogmr_target_defaults target)
  endfunction()
  set(ILOGMR_NO_INSTALL_CORE ON)
  add_subdirectory(../ilogmr ${CMAKE_CURRENT_BINARY_DIR}/core)
  set(ilogmr_python_standalone ON)
endif()

set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)   # Debian's pybind11-dev
pybind11_add_module(ilogmr_python MODULE NO_EXTRAS ilogmr_python.cpp)  # NO_EXTRAS: no LTO, no strip
set_target_properties(ilogmr_python PROPERTIES OUTPUT_NAME ilogmr LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(ilogmr_python PRIVATE ilogmr::core)
target_include_directories(ilogmr_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # protocol/arm_features.hpp
target_compile_definitions(ilogmr_python PRIVATE ILOGMR_VERSION="${PROJECT_VERSION}")
ilogmr_target_defaults(ilogmr_python)
if(ilogmr_python_standalone)
  install(TARGETS ilogmr_python LIBRARY DESTINATION .)
endif()
