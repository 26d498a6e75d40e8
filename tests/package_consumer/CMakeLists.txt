# A project outside ilogmr that uses its installed CMake package (tests/package_consumer_test.sh).
cmake_minimum_required(VERSION 3.16)
project(ilogmr_package_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ilogmr 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ilogmr::core)
