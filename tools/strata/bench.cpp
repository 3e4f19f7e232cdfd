// strata bench: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "(not implemented yet)");
  cmd->callback([] { run_guarded("bench", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
