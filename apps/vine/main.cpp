// `vine`: the command-line tool (kinematics, calibrate, camera, hardware, imu, demo, op, replay, plot, report, export, evaluate).
// Exit status: 0 success, 1 failure of the run, 2 bad input (see cli_support.hpp).
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_support.hpp"
#include "vine/demand.hpp"
#include "vine/io/closest_name.hpp"

namespace {

// CLI11 takes an unknown subcommand for a stray positional and says "A subcommand is
// required": name the unknown word instead, with the closest known subcommand.
void checkSubcommandNames(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  std::string path = "vine";
  for (int k = 1; k < argc && level->get_require_subcommand_min() > 0; ++k) {
    const std::string word = argv[k];
    if (word.empty() || word[0] == '-') return;  // an option: CLI11's own checks from here
    std::vector<std::string> names;
    CLI::App* next = nullptr;
    for (CLI::App* sub : level->get_subcommands([](CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
      if (sub->get_name() == word) next = sub;
    }
    if (!next) throw vine::InvalidInput(path + ": unknown command '" + word + "'" + vine::io::didYouMean(word, names));
    level = next;
    path += " " + word;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vine: kinematics, calibration and tools for soft growing vine robots"};
  app.require_subcommand(1);
  vine::cli::addKinematicsCommands(app);
  vine::cli::addHardwareCommands(app);
  vine::cli::addImuCommands(app);
  vine::cli::addDemoCommands(app);
  vine::cli::addCalibrateCommands(app);
  vine::cli::addCameraCommands(app);
  vine::cli::addOperatorCommands(app);
  vine::cli::addKeyCommands(app);
  vine::cli::addReplayCommands(app);
  vine::cli::addPlotCommands(app);
  vine::cli::addReportCommands(app);
  vine::cli::addExportCommands(app);
  vine::cli::addEvaluateCommands(app);
  try {
    checkSubcommandNames(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "vine: error: " << e.what() << " (run with --help for usage)" << std::endl;
    return vine::cli::kExitBadInput;
  } catch (const vine::cli::CheckFailed&) {
    return vine::cli::kExitFailure;
  } catch (const vine::cli::BadInputReported&) {
    return vine::cli::kExitBadInput;
  } catch (const vine::InvalidInput& e) {
    std::cerr << "vine: error: " << e.what() << std::endl;
    return vine::cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "vine: failed: " << e.what() << std::endl;
    return vine::cli::kExitFailure;
  }
  return vine::cli::kExitOk;
}
