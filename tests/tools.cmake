# Tests of the demonstration tools: store, CSV reader, recorder, teacher tasks.
ilogmr_add_test(demo_store_test SOURCES demo_store_test.cpp LIBS ilogmr::store SQLite::SQLite3 LABELS tools store)
ilogmr_add_test(demo_store_migration_test SOURCES demo_store_migration_test.cpp LIBS ilogmr::store SQLite::SQLite3
                LABELS tools store)
ilogmr_add_test(demo_csv_test SOURCES demo_csv_test.cpp LIBS ilogmr::store LABELS tools store)
ilogmr_add_test(points_csv_test SOURCES points_csv_test.cpp LIBS ilogmr::store LABELS tools store)
ilogmr_add_test(teacher_tasks_test SOURCES teacher_tasks_test.cpp LIBS ilogmr::teacher LABELS tools teacher)
ilogmr_add_test(teacher_style_b_test SOURCES teacher_style_b_test.cpp LIBS ilogmr::teacher LABELS tools teacher)
ilogmr_add_test(task_recorder_test SOURCES task_recorder_test.cpp LIBS ilogmr::recorder ilogmr::store LABELS tools recorder)
ilogmr_add_test(recorder_test SOURCES recorder_test.cpp LIBS ilogmr::recorder ilogmr::store LABELS tools recorder
                TIMEOUT 120)
add_dependencies(recorder_test ilogmr-recorder)  # the command-line test runs the program
# The teacher against the real simulator and recorder, as processes over udpm.
ilogmr_add_script_test(teacher_test teacher_test.sh LABELS tools teacher TIMEOUT 300)
# ilogmr-recorder import: all or nothing, the live recorder's plausibility bounds, errors naming file:line.
ilogmr_add_script_test(recorder_import_test recorder_import_test.sh LABELS tools recorder TIMEOUT 120)
ilogmr_add_script_test(recorder_task_space_test recorder_task_space_test.sh LABELS tools recorder TIMEOUT 120)
