# ilogmr::core — the ILO-GMR algorithm (paper section II).
add_library(ilogmr_core STATIC
  options.cpp
  standardizer.cpp
  sample_store.cpp
  neighbor_index.cpp
  kernels.cpp
  gmm.cpp
  gmr.cpp
  local_model.cpp
  model.cpp)
add_library(ilogmr::core ALIAS ilogmr_core)
# Users include only the public headers (ilogmr/model.hpp, ilogmr/options.hpp); the internal
# headers beside the sources are the library's own.
target_include_directories(ilogmr_core PUBLIC ${PROJECT_SOURCE_DIR}/src/ilogmr/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_core PUBLIC Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
ilogmr_target_defaults(ilogmr_core)
# Every search path must compute bit-identical distances (the kNN results are canonical):
# no contraction of a*b+c into FMAs that one path would get and another not.
target_compile_options(ilogmr_core PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
