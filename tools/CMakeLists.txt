# Programs around the controller: recorder, teacher, experiment runner, SARCOS benchmark, fuzzers.
foreach(dir recorder teacher runner sarcos fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
