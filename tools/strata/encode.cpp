// strata encode: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_encode_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("encode", "(not implemented yet)");
  cmd->callback([] { run_guarded("encode", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
