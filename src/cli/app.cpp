#include "cli/app.hpp"

namespace ilogmr::cli {

const char* project_version() { return ILOGMR_VERSION; }

void add_version_flag(CLI::App& app, const std::string& program) {
  app.set_version_flag("--version", program + " " + project_version(), "Print the program's version and exit");
}

}  // namespace ilogmr::cli
