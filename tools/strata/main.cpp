// strata: command-line tool for compressing animated meshes in glTF.
#include <iostream>

#include "command.h"
#include "common/error.h"

namespace strata::cli {

int g_exit_code = 0;

int run_guarded(const std::string& command, const std::function<void()>& body) {
  try {
    body();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "strata " << command << ": error: " << e.what() << "\n";
    g_exit_code = 1;
    return 1;
  }
}

}  // namespace strata::cli

int main(int argc, char** argv) {
  using namespace strata::cli;
  CLI::App app{"strata: layered predictive compression of animated meshes in glTF"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "strata 0.1.0");
  // --help shows every option's default (subcommands copy these option defaults when created).
  app.option_defaults()->always_capture_default();
  add_import_command(app);
  add_export_command(app);
  add_info_command(app);
  add_compare_command(app);
  add_layers_command(app);
  add_encode_command(app);
  add_decode_command(app);
  add_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return g_exit_code;
}
