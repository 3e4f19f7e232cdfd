// strata: command-line tool for compressing animated meshes in glTF.
#include <csignal>
#include <iostream>

#include "codec/codec.h"
#include "command.h"
#include "common/error.h"
#include "common/files.h"
#include "common/os.h"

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

namespace {

// Ctrl-C or kill during a write: remove the temporaries, then die of the signal as without us.
void remove_temporaries_and_reraise(int signal_number) {
  strata::remove_live_temporaries();
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

}  // namespace
void add_max_memory_option(CLI::App& cmd, uint64_t& mib, const std::string& work) {
  mib = kDefaultMaxMemory >> 20;
  cmd.add_option("--max-memory", mib, "refuse files that need more than this many MiB (reading, buffers, " + work + ")")
      ->check(CLI::Range(uint64_t(1), uint64_t(1) << 24))
      ->default_val(kDefaultMaxMemory >> 20);
}

}  // namespace strata::cli

int main(int argc, char** argv) {
  using namespace strata::cli;
  strata::os::on_termination_signals(remove_temporaries_and_reraise);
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
