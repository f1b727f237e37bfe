#pragma once
// Shared pieces of the `vine` command-line tool.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vine/bus/lcm_log.hpp"
#include "vine/kinematics.hpp"

namespace vine::cli {

/// Exit statuses of every Vine tool.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // the run itself failed (e.g. calibration diverged)
inline constexpr int kExitBadInput = 2;   // bad input: a message names the file/line/key

/// Comma-separated numbers, one per name; throws vine::InvalidInput naming `option` and the
/// field ("--pixel: v 'x' is not a number") or `expected` ("expected two pixels U,V").
std::vector<double> parseNumberList(const std::string& text, const std::string& option,
                                    const std::vector<std::string>& names, const std::string& expected);

/// "P1,P2,P3" in kPa; throws vine::InvalidInput naming `option`.
Pressures parsePressureList(const std::string& text, const std::string& option);

/// Prints one JSON object on stdout (one line, numbers with round-trip precision).
void printJson(const nlohmann::json& object);

nlohmann::json matrixRowsJson(const Eigen::MatrixXd& matrix);  // rows of columns
nlohmann::json vectorJson(const Eigen::Vector3d& vector);

/// Progress on stderr ("\r[#####     ] 52%"), only when stderr is a terminal unless forced;
/// `note` (e.g. the time left) follows the percentage and redraws the line when it changes.
class ProgressBar {
 public:
  ProgressBar(std::uint64_t total, bool enabled);
  void update(std::uint64_t done, const std::string& note = "");
  void finish();

 private:
  std::uint64_t total_;
  bool enabled_;
  int last_percent_ = -1;
  std::string last_note_;
};

bool stderrIsTerminal();

/// Thrown by a command whose run completed but whose result is a failure (exit status 1,
/// the command has printed why).
struct CheckFailed {};

/// Thrown by a command that has printed its bad-input message itself (exit status 2).
struct BadInputReported {};

/// After reading a log: nothing if it had no defect; a truncated last event (the writer stopped
/// mid-event) is a warning; any other defect (corruption inside the file) is one line on stderr
/// naming the file and the byte offset, then BadInputReported (exit 2), or with `accept` only a
/// warning.
void reportLogDefect(const std::string& command, const std::string& path, const std::optional<bus::LogDefect>& defect,
                     std::int64_t events_before, bool accept);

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
