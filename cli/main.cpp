// csrd: synthetic CSRD-style datasets, the registration pipeline and its benchmark.
#include <CLI/CLI.hpp>
#include <iostream>
#include <new>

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
  } catch (const std::bad_alloc&) {
    // Inputs are size-checked before allocation (docs/testing.md); reaching this means a
    // request within the limits still needs more memory than this machine has.
    std::cerr << "csrd: error: out of memory: the request needs more memory than this machine "
                 "has (fewer --threads, smaller images or fewer frames per run)\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "csrd: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
