// strata layers: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_layers_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("layers", "(not implemented yet)");
  cmd->callback([] { run_guarded("layers", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
