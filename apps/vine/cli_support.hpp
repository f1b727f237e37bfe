#pragma once
// Shared pieces of the `vine` command-line tool.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vine/bus/lcm_log.hpp"
#include "vine/kinematics.hpp"
#include "vine/tools/command_outcome.hpp"
#include "vine/tools/json_support.hpp"
#include "vine/tools/progress_bar.hpp"

namespace vine::cli {

/// Exit statuses of every Vine tool.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // the run itself failed (e.g. calibration diverged)
inline constexpr int kExitBadInput = 2;   // bad input: a message names the file/line/key

/// The tool's one comma-list parser: finite numbers, one per name (any count of them when
/// `names` is empty); throws vine::InvalidInput
/// naming `option` and the field ("--pixel: v 'x' is not a number", "--pixel: u 'nan' is not a
/// finite number") or `expected` ("--pixel: expected a pixel U,V, got '1'"). NaN and infinities
/// are rejected everywhere: no option means anything by them, and a NaN must never reach a
/// message or a model.
std::vector<double> parseNumberList(const std::string& text, const std::string& option,
                                    const std::vector<std::string>& names, const std::string& expected);

/// The same for a list of any length (at least one number), e.g. "--growth-pressures-kpa 1,2,3".
std::vector<double> parseNumberList(const std::string& text, const std::string& option);

/// "P1,P2,P3" in kPa; throws vine::InvalidInput naming `option`.
Pressures parsePressureList(const std::string& text, const std::string& option);

/// Prints one JSON object on stdout (one line, numbers with round-trip precision).
void printJson(const nlohmann::json& object);

using tools::matrixRowsJson;  // Eigen values in JSON (vine/tools/json_support.hpp)
using tools::vectorJson;

using tools::ProgressBar;
using tools::stderrIsTerminal;

// A run that completed with a failed result (exit 1), bad input already reported (exit 2),
// and the shared policy for a defective log (vine/tools/command_outcome.hpp).
using tools::BadInputReported;
using tools::CheckFailed;
using tools::checkLogDefect;

/// Adds the subcommands; each registers its own callback.
void addKinematicsCommands(CLI::App& app);
void addKeyCommands(CLI::App& app);
void addHardwareCommands(CLI::App& app);
void addImuCommands(CLI::App& app);
void addDemoCommands(CLI::App& app);
void addCalibrateCommands(CLI::App& app);
void addCameraCommands(CLI::App& app);
void addOperatorCommands(CLI::App& app);
void addReplayCommands(CLI::App& app);
void addPlotCommands(CLI::App& app);
void addReportCommands(CLI::App& app);
void addExportCommands(CLI::App& app);
void addEvaluateCommands(CLI::App& app);

}  // namespace vine::cli
