// What every program of the project does with its command line: `--version` prints
// "<program> <project version>" (the version of the top-level CMake project) and exits 0, and a
// parse error (unknown flag, bad value, ...) prints CLI11's message and exits kExitUsage (2).
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "cli/parse_exit.hpp"

namespace ilogmr::cli {

//! The project version (CMake PROJECT_VERSION), e.g. "0.1.0".
const char* project_version();

//! Adds `--version`, printing "<program> <project_version()>".
void add_version_flag(CLI::App& app, const std::string& program);

}  // namespace ilogmr::cli

//! Like CLI11_PARSE, but a parse error returns parse_error_exit_code() from the calling function
//! (0 for --help and --version, 2 for every usage error) instead of CLI11's own codes.
#define ILOGMR_CLI_PARSE(app, argc, argv)                                                            \
  do {                                                                                               \
    try {                                                                                            \
      (app).parse((argc), (argv));                                                                   \
    } catch (const CLI::ParseError& ilogmr_parse_error_) {                                           \
      return ::ilogmr::cli::parse_error_exit_code((app), ilogmr_parse_error_, std::cout, std::cerr); \
    }                                                                                                \
  } while (false)
