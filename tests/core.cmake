# Tests of the ILO-GMR core library (src/ilogmr).
foreach(t options standardizer neighbor_index gmm gmr local_model model)
  ilogmr_add_test(${t}_test SOURCES ${t}_test.cpp LIBS ilogmr::core LABELS core TIMEOUT 120)
endforeach()
ilogmr_add_test(model_alloc_test SOURCES model_alloc_test.cpp alloc_guard.cpp LIBS ilogmr::core LABELS core TIMEOUT 120)
