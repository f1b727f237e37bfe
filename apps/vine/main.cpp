// `vine`: the command-line tool (kinematics, calibrate, camera, hardware, imu, demo, op, replay, plot, report, evaluate).
// Exit status: 0 success, 1 failure of the run, 2 bad input (see cli_support.hpp).
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_support.hpp"
#include "vine/demand.hpp"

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
  vine::cli::addReplayCommands(app);
  vine::cli::addPlotCommands(app);
  vine::cli::addReportCommands(app);
  vine::cli::addEvaluateCommands(app);
  try {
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
