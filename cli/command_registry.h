// Command groups register a function that adds their subcommands to the csrd app.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace csrd::cli {

using CommandAdder = std::function<void(CLI::App&)>;
std::vector<CommandAdder>& command_registry();

struct RegisterCommands {
  explicit RegisterCommands(CommandAdder adder) { command_registry().push_back(std::move(adder)); }
};

// "a,b,,c" -> {"a", "b", "c"} (list options such as --methods, --columns).
std::vector<std::string> split_comma_list(const std::string& text);

// Threads for TBB (0 = all cores); a command calls this before parallel work.
void add_threads_option(CLI::App& command, int& threads);

}  // namespace csrd::cli
