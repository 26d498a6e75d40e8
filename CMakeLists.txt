cmake_minimum_required(VERSION 3.25)
project(ilogmr VERSION 0.1.0 DESCRIPTION "Incremental Local Online Gaussian Mixture Regression over LCM"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(ILOGMR_NATIVE "Compile with -march=native (not portable)" OFF)
option(ILOGMR_WERROR "Treat warnings as errors" OFF)
option(ILOGMR_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(ILOGMR_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")
# Only the library ilogmr::core (and its installed CMake package): needs Eigen and nanoflann, nothing
# else (no LCM, Box2D, SQLite, CLI11, GoogleTest).
option(ILOGMR_CORE_ONLY "Build only the core library ilogmr::core and its package" OFF)

include(CTest)

# The core's dependencies (also those of the installed package, src/ilogmr/ilogmrConfig.cmake.in).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)
if(NOT ILOGMR_CORE_ONLY)
  find_package(box2d REQUIRED)
  find_package(SQLite3 REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)   # Debian nlohmann-json3-dev: results.json of the experiment
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)   # Debian's LCM 1.3.1 ships pkg-config only
  find_program(LCM_GEN lcm-gen REQUIRED)
endif()

# Strict warnings for our own targets only.
function(ilogmr_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference)
  if(ILOGMR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(ILOGMR_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()

if(ILOGMR_SANITIZE)
  add_compile_options(-fsanitize=${ILOGMR_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${ILOGMR_SANITIZE})
  if(ILOGMR_SANITIZE MATCHES "undefined")
    # GCC 12's vptr check aborts inside LCM's C++ callback wrapper (lcm-cpp-impl.hpp), which
    # casts the handler object through void*; the rest of UBSan stays on.
    add_compile_options(-fno-sanitize=vptr)
  endif()
endif()

set(ILOGMR_PYTHON ${CMAKE_SOURCE_DIR}/.venv/bin/python CACHE FILEPATH "Python of the project venv")
# The Python module `ilogmr` (src/python, Debian's pybind11-dev), built for the venv's Python. Not in
# sanitizer builds by default (an instrumented module needs the sanitizer runtime preloaded into python).
if(ILOGMR_CORE_ONLY OR ILOGMR_SANITIZE)
  option(ILOGMR_PYTHON_BINDINGS "Build the Python module ilogmr (src/python; needs pybind11-dev)" OFF)
else()
  option(ILOGMR_PYTHON_BINDINGS "Build the Python module ilogmr (src/python; needs pybind11-dev)" ON)
endif()

if(ILOGMR_CORE_ONLY)
  add_subdirectory(src/ilogmr)
else()
  add_subdirectory(lcmtypes)
  add_subdirectory(src)
  add_subdirectory(sim)
  add_subdirectory(tools)
endif()
if(ILOGMR_PYTHON_BINDINGS)
  if(EXISTS ${ILOGMR_PYTHON})
    set(Python_EXECUTABLE ${ILOGMR_PYTHON})
  endif()
  add_subdirectory(src/python)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
