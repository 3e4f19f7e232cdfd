// strata import: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_import_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("import", "(not implemented yet)");
  cmd->callback([] { run_guarded("import", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
