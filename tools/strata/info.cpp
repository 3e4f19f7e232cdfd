// strata info: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "(not implemented yet)");
  cmd->callback([] { run_guarded("info", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
