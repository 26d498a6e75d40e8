#include "cli/parse_exit.hpp"

#include <CLI/CLI.hpp>

namespace ilogmr::cli {

int parse_error_exit_code(const CLI::App& app, const CLI::ParseError& e, std::ostream& out, std::ostream& err) {
  const int code = app.exit(e, out, err);
  return code == static_cast<int>(CLI::ExitCodes::Success) ? 0 : kExitUsage;
}

}  // namespace ilogmr::cli
