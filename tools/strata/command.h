// Shared pieces of the strata CLI: every command registers itself on the CLI11 app through one
// add_*_command function, listed here and called from main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace strata::cli {

void add_import_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_layers_command(CLI::App& app);
void add_encode_command(CLI::App& app);
void add_decode_command(CLI::App& app);
void add_bench_command(CLI::App& app);

// Runs a command body: catches strata::Error and std::exception, prints "strata <cmd>: message"
// on stderr and returns exit code 1. Use as the callback of every subcommand.
int run_guarded(const std::string& command, const std::function<void()>& body);

// Adds --max-memory MIB (default kDefaultMaxMemory): the cap on the memory one input file may make
// the command take (reading it, its buffers and decoded data, and what `work` names), which the
// command converts with << 20 and passes to the library.
void add_max_memory_option(CLI::App& cmd, uint64_t& mib, const std::string& work);

// Exit code the subcommand callback wants main() to return.
extern int g_exit_code;

}  // namespace strata::cli
