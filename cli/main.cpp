// csrd: synthetic CSRD-style datasets, the registration pipeline and its benchmark.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/command_registry.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "csrd - synthetic dataset generator and benchmark for calibration-free camera and subject "
      "registration in the bird's-eye view"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("csrd ") + CSRD_VERSION);
  for (const auto& add : csrd::cli::command_registry()) add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const csrd::InputError& e) {
    std::cerr << "csrd: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "csrd: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
