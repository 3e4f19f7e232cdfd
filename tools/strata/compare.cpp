// strata compare: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_compare_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("compare", "(not implemented yet)");
  cmd->callback([] { run_guarded("compare", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
