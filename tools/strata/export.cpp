// strata export: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "(not implemented yet)");
  cmd->callback([] { run_guarded("export", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
