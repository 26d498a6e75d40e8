// One exit code for every usage error of a program built on CLI11: 2 (what the controller's own
// checks use), 0 for --help and --version. CLI11's own codes (103-110 for a missing
// configuration file, an unknown key, a non-numeric value, an unknown flag, ...) are not used.
#pragma once

#include <ostream>

namespace CLI {
class App;
class ParseError;
}  // namespace CLI

namespace ilogmr::cli {

//! Exit code of every usage error (bad flag, bad value, bad configuration file).
constexpr int kExitUsage = 2;

//! Prints what CLI11 prints for `e` (the help or version text on `out`, the error on `err`) and
//! returns the exit code: 0 for --help and --version, kExitUsage for every other parse error.
int parse_error_exit_code(const CLI::App& app, const CLI::ParseError& e, std::ostream& out, std::ostream& err);

}  // namespace ilogmr::cli
