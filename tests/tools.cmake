# Tests of the demonstration tools: store, CSV reader, recorder, teacher tasks.
ilogmr_add_test(demo_store_test SOURCES demo_store_test.cpp LIBS ilogmr::store SQLite::SQLite3 LABELS tools store)
ilogmr_add_test(demo_csv_test SOURCES demo_csv_test.cpp LIBS ilogmr::store LABELS tools store)
if(TARGET ilogmr::teacher)
  ilogmr_add_test(teacher_tasks_test SOURCES teacher_tasks_test.cpp LIBS ilogmr::teacher LABELS tools teacher)
endif()
if(TARGET ilogmr::recorder)
  ilogmr_add_test(recorder_test SOURCES recorder_test.cpp LIBS ilogmr::recorder ilogmr::store LABELS tools recorder
                  TIMEOUT 120)
endif()
if(TARGET recorder_test AND TARGET ilogmr-recorder)
  add_dependencies(recorder_test ilogmr-recorder)  # the command-line test runs the program
endif()
# The teacher against the real simulator and recorder, as processes over udpm.
if(TARGET ilogmr-sim AND TARGET ilogmr-teacher AND TARGET ilogmr-recorder)
  ilogmr_add_script_test(teacher_test teacher_test.sh LABELS tools teacher TIMEOUT 300)
endif()
