# src/ilogmr: the algorithm (ilogmr::core). src/protocol: messages glue, scene, the arm's state (ilogmr::protocol).
# src/store: the demonstration store. src/cli: the model's flags (ilogmr::cli). src/controller: the daemon.
# src/bench: ilogmr-bench. src/examples: short examples of the core library.
add_subdirectory(ilogmr)
add_subdirectory(protocol)
add_subdirectory(store)
add_subdirectory(cli)
add_subdirectory(controller)
add_subdirectory(bench)
add_subdirectory(examples)
