# src/ilogmr: the algorithm (ilogmr::core). src/protocol: messages glue, scene, store (ilogmr::protocol).
# src/controller: the daemon. src/bench: ilogmr-bench.
foreach(dir ilogmr protocol store controller bench examples)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
