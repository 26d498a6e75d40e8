# Fuzz targets for every path that decodes bytes from the wire (controller, recorder) and for the
# demonstration CSV reader. Each target is one LLVMFuzzerTestOneInput, built two ways:
#  - always (any compiler): fuzz_<name>_replay, the target with a small driver that replays files
#    and seeded mutations of them (ctest label "corpus"; also runs under tools/sanitize);
#  - with -DILOGMR_BUILD_FUZZERS=ON and clang: fuzz_<name>, a libFuzzer binary with ASan+UBSan
#    (tools/fuzz-run configures the separate clang tree build-fuzz and runs them).
# ilogmr-fuzz-seeds writes the starting corpora (binary seeds are generated, never committed).

# Option and compiler checks: the libFuzzer binaries need clang.
set(ILOGMR_FUZZ_LIBFUZZER OFF)
if(ILOGMR_BUILD_FUZZERS)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(ILOGMR_FUZZ_LIBFUZZER ON)
  else()
    message(WARNING "ILOGMR_BUILD_FUZZERS needs clang (configure with CC=clang CXX=clang++); "
                    "building only the replay drivers")
  endif()
endif()

# Coverage (and sanitizers, unless the whole tree has them) for the libraries under test.
set(ILOGMR_FUZZ_SAN "address,undefined")
function(ilogmr_fuzz_instrument lib)
  if(NOT ILOGMR_FUZZ_LIBFUZZER)
    return()
  endif()
  get_property(done TARGET ${lib} PROPERTY ILOGMR_FUZZ_INSTRUMENTED)
  if(done)
    return()
  endif()
  set_property(TARGET ${lib} PROPERTY ILOGMR_FUZZ_INSTRUMENTED ON)
  get_target_property(type ${lib} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  if(NOT ILOGMR_SANITIZE)
    target_compile_options(${lib} PRIVATE -fsanitize=${ILOGMR_FUZZ_SAN} -fno-omit-frame-pointer)
  endif()
endfunction()

# ilogmr_add_fuzzer(<name> SOURCES ... LIBS ... INSTRUMENT <libs to instrument>)
function(ilogmr_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;INSTRUMENT" ${ARGN})
  add_executable(fuzz_${name}_replay fuzz_replay_main.cpp ${F_SOURCES})
  ilogmr_target_defaults(fuzz_${name}_replay)
  target_include_directories(fuzz_${name}_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name}_replay PRIVATE ${F_LIBS})
  if(ILOGMR_FUZZ_LIBFUZZER)
    add_executable(fuzz_${name} ${F_SOURCES})
    ilogmr_target_defaults(fuzz_${name})
    target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${ILOGMR_FUZZ_SAN} -fno-omit-frame-pointer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${ILOGMR_FUZZ_SAN})
    foreach(lib ${F_INSTRUMENT})
      ilogmr_fuzz_instrument(${lib})
    endforeach()
    set_property(GLOBAL APPEND PROPERTY ILOGMR_FUZZERS fuzz_${name})
  endif()
  set_property(GLOBAL APPEND PROPERTY ILOGMR_FUZZ_REPLAYS fuzz_${name}_replay)
endfunction()

add_executable(ilogmr-fuzz-seeds fuzz_seeds.cpp)
ilogmr_target_defaults(ilogmr-fuzz-seeds)
target_link_libraries(ilogmr-fuzz-seeds PRIVATE ilogmr::protocol)

ilogmr_add_fuzzer(demo_csv SOURCES fuzz_demo_csv.cpp LIBS ilogmr::store INSTRUMENT ilogmr_store)

ilogmr_add_fuzzer(controller_state SOURCES fuzz_controller_state.cpp LIBS ilogmr::controller_base
                  INSTRUMENT ilogmr_controller_base)
ilogmr_add_fuzzer(controller_sample SOURCES fuzz_controller_sample.cpp LIBS ilogmr::controller_base
                  INSTRUMENT ilogmr_controller_base)
ilogmr_add_fuzzer(controller_limits SOURCES fuzz_controller_limits.cpp LIBS ilogmr::controller_base
                  INSTRUMENT ilogmr_controller_base)
ilogmr_add_fuzzer(controller_io SOURCES fuzz_controller_io.cpp LIBS ilogmr::controller ilogmr::counting_malloc
                  INSTRUMENT ilogmr_controller ilogmr_controller_base)  # not the core: EM is slow under coverage
ilogmr_add_fuzzer(recorder SOURCES fuzz_recorder.cpp LIBS ilogmr::recorder ilogmr::store
                  INSTRUMENT ilogmr_recorder ilogmr_store)

if(ILOGMR_FUZZ_LIBFUZZER)
  get_property(fuzzers GLOBAL PROPERTY ILOGMR_FUZZERS)
  add_custom_target(ilogmr_fuzzers DEPENDS ${fuzzers} ilogmr-fuzz-seeds)
endif()
get_property(replays GLOBAL PROPERTY ILOGMR_FUZZ_REPLAYS)
add_custom_target(ilogmr_fuzz_replays DEPENDS ${replays} ilogmr-fuzz-seeds)
