# The durable demonstration store (SQLite) and the reader of demonstration CSV files.
add_library(ilogmr_store demo_store.cpp demo_csv.cpp points_csv.cpp)
add_library(ilogmr::store ALIAS ilogmr_store)
ilogmr_target_defaults(ilogmr_store)
target_include_directories(ilogmr_store PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_store PUBLIC ilogmr::protocol ilogmr::task_space PRIVATE SQLite::SQLite3 Threads::Threads)
