// strata decode: not built yet (see the issue that owns this command).
#include "command.h"

namespace strata::cli {

void add_decode_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("decode", "(not implemented yet)");
  cmd->callback([] { run_guarded("decode", [] { throw std::runtime_error("not implemented yet"); }); });
}

}  // namespace strata::cli
