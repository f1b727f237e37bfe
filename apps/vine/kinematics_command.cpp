// `vine kinematics fk | jacobian | workspace | curvature`.
#include <cmath>
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/tools/workspace_output.hpp"

namespace vine::cli {
namespace {

struct JointOptions {
  std::string robot_path;
  double alpha = 1.0;
  std::string pressures = "0,0,0";
  bool extrapolate = false;

  LimitPolicy policy() const {
    return extrapolate ? LimitPolicy::kAllowUpperExtrapolation : LimitPolicy::kEnforce;
  }
};

void addJointOptions(CLI::App& command, JointOptions& o) {
  command.add_option("--robot", o.robot_path, "Robot YAML file (config/robot.yaml schema)")
      ->required();
  command.add_option("--alpha", o.alpha, "Growth ratio alpha (length / l_eq)")->capture_default_str();
  command.add_option("--pressures", o.pressures, "sPAM pressures P1,P2,P3 in kPa")->capture_default_str();
  command.add_flag("--extrapolate", o.extrapolate,
                   "Allow alpha and pressures beyond the robot's upper limits (never negative)");
}

nlohmann::json forwardKinematicsJson(const KinematicsModel& model, double alpha,
                                     const Pressures& p) {
  const ArcParameters arc = model.arcParameters(alpha, p);
  const TipPose pose = model.tipPose(alpha, p);
  return {{"phi_rad", arc.phi_rad},
          {"theta_rad", arc.theta_rad},
          {"length_m", arc.length_m},
          {"spam_lengths_m", arc.spam_lengths_m},
          {"tip_position_m", vectorJson(pose.p_BaseTip_Base)},
          {"tip_rotation", matrixRowsJson(pose.R_BaseTip)}};
}

const std::vector<std::string> kBatchInputColumns = {"alpha", "p1_kpa", "p2_kpa", "p3_kpa"};
constexpr const char* kBatchOutputHeader = "alpha,p1_kpa,p2_kpa,p3_kpa,phi_rad,theta_rad,length_m,x_m,y_m,z_m\n";

void checkBatchRow(const KinematicsModel& model, const JointOptions& o, const io::NumericTable& table,
                   std::size_t r, const std::string& where) {
  try {
    model.checkJoints(table.at(r, 0), {table.at(r, 1), table.at(r, 2), table.at(r, 3)}, o.policy());
  } catch (const InvalidInput& e) {
    throw InvalidInput(where + ":" + std::to_string(table.line_numbers[r]) + ": " + e.what());
  }
}

void appendBatchRow(const KinematicsModel& model, const io::NumericTable& table, std::size_t r, std::string& out) {
  const double alpha = table.at(r, 0);
  const Pressures p(table.at(r, 1), table.at(r, 2), table.at(r, 3));
  const Eigen::Vector3d x = model.arcCoordinates(alpha, p);
  const double theta = std::hypot(x[1], x[2]);
  const Eigen::Vector3d tip = tipPositionFromArcCoordinates<double>(x);
  const double fields[] = {alpha,  p[0], p[1], p[2], theta > 0 ? std::atan2(x[2], x[1]) : 0.0,
                           theta,  x[0], tip[0], tip[1], tip[2]};
  for (std::size_t k = 0; k < std::size(fields); ++k) {
    if (k) out.push_back(',');
    io::appendNumber(out, fields[k]);
  }
  out.push_back('\n');
}

// Batch: every row is read and checked before anything is computed or written.
void runBatchForwardKinematics(const KinematicsModel& model, const JointOptions& o,
                               const std::string& input_path, const std::string& output_path) {
  const io::NumericTable table = io::readNumericCsv(input_path, kBatchInputColumns);
  for (std::size_t r = 0; r < table.rows(); ++r) checkBatchRow(model, o, table, r, input_path);
  std::string out = kBatchOutputHeader;
  out.reserve(out.size() + table.rows() * 200);
  for (std::size_t r = 0; r < table.rows(); ++r) appendBatchRow(model, table, r, out);
  io::writeTextFileAtomically(output_path, out);
}

// Stream (--input - --output -): the header, then one output row per input row, flushed as
// it is read, for a caller that asks as it goes (vine_tools' model shapes in `vine export`
// and the Foxglove bridge). A bad row ends the stream with exit 2 naming its line.
void runStreamForwardKinematics(const KinematicsModel& model, const JointOptions& o) {
  std::string header, line, out;
  if (!std::getline(std::cin, header)) throw InvalidInput("stdin: empty (expected the header alpha,p1_kpa,p2_kpa,p3_kpa)");
  std::cout << kBatchOutputHeader << std::flush;
  for (int line_number = 2; std::getline(std::cin, line); ++line_number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    io::NumericTable row;
    try {
      row = io::parseNumericCsv(header + "\n" + line + "\n", "stdin", kBatchInputColumns);
    } catch (const InvalidInput& e) {  // it names line 2 of its two-line text: name the stream's line
      const std::string message = e.what();
      const std::string parsed_at = "stdin:2";
      if (message.rfind(parsed_at, 0) != 0) throw;
      throw InvalidInput("stdin:" + std::to_string(line_number) + message.substr(parsed_at.size()));
    }
    row.line_numbers[0] = line_number;
    checkBatchRow(model, o, row, 0, "stdin");
    out.clear();
    appendBatchRow(model, row, 0, out);
    std::cout << out << std::flush;
  }
}

void addForwardKinematics(CLI::App& parent) {
  auto o = std::make_shared<JointOptions>();
  auto input = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  CLI::App* fk = parent.add_subcommand(
      "fk", "Forward kinematics: one configuration as JSON, or a CSV batch (--input/--output)");
  addJointOptions(*fk, *o);
  fk->add_option("--input", *input, "Batch input CSV with header alpha,p1_kpa,p2_kpa,p3_kpa ('-': stream from stdin)");
  fk->add_option("--output", *output,
                 "Batch output CSV (adds phi_rad,theta_rad,length_m,x_m,y_m,z_m; '-' with --input -: stdout, a row per row)");
  fk->callback([o, input, output] {
    if (input->empty() != output->empty()) {
      throw InvalidInput("--input and --output go together (batch mode)");
    }
    const KinematicsModel model(io::loadRobotYaml(o->robot_path));
    if ((*input == "-") != (*output == "-")) throw InvalidInput("--input - and --output - go together (stream mode)");
    if (*input == "-") return runStreamForwardKinematics(model, *o);
    if (!input->empty()) return runBatchForwardKinematics(model, *o, *input, *output);
    const Pressures p = parsePressureList(o->pressures, "--pressures");
    model.checkJoints(o->alpha, p, o->policy());
    printJson(forwardKinematicsJson(model, o->alpha, p));
  });
}

void addJacobian(CLI::App& parent) {
  auto o = std::make_shared<JointOptions>();
  CLI::App* jac = parent.add_subcommand(
      "jacobian", "Physical Jacobian (6x4): tip velocity and angular velocity (base frame) per "
                  "unit rate of (alpha, p1, p2, p3)");
  addJointOptions(*jac, *o);
  jac->callback([o] {
    const KinematicsModel model(io::loadRobotYaml(o->robot_path));
    const Pressures p = parsePressureList(o->pressures, "--pressures");
    model.checkJoints(o->alpha, p, o->policy());
    printJson({{"jacobian", matrixRowsJson(model.physicalJacobian(o->alpha, p))}});
  });
}

void addWorkspace(CLI::App& parent) {
  auto o = std::make_shared<tools::WorkspaceCommandOptions>();
  CLI::App* ws = parent.add_subcommand(
      "workspace", "Workspace of Eq. 32 (Fig. 8): random samples to CSV or PLY, optional PNG");
  ws->add_option("--robot", o->robot_path, "Robot YAML file")->required();
  ws->add_option("--samples", o->sweep.samples, "Number of random joint samples")->capture_default_str();
  ws->add_option("--seed", o->sweep.seed, "Random seed")->capture_default_str();
  ws->add_option("--alpha", o->sweep.alpha,
                 "Fix alpha (the steering surface at one length) instead of sampling it");
  ws->add_option("--output", o->output_path, "Output points: FILE.csv or FILE.ply")->required();
  ws->add_option("--plot", o->plot_path, "PNG of Fig. 8: steering surface and workspace, 3-D "
                                         "view and y = 0 cross-sections");
  ws->add_flag("--progress,!--no-progress", o->progress,
               "Progress bar on stderr (default: when stderr is a terminal)");
  o->progress = stderrIsTerminal();
  ws->callback([o, ws] {
    o->sweep.fixed_alpha = ws->count("--alpha") > 0;
    tools::runWorkspaceCommand(*o);
  });
}

void addCurvature(CLI::App& parent) {
  auto robot_path = std::make_shared<std::string>();
  auto spam = std::make_shared<int>(1);
  auto points = std::make_shared<int>(8);
  CLI::App* cmd = parent.add_subcommand(
      "curvature", "Curvature against one sPAM's pressure: Eq. 52's k1, k2, exact from the model");
  cmd->add_option("--robot", *robot_path, "Robot YAML file")->required();
  cmd->add_option("--spam", *spam, "Which sPAM (1..3)")->capture_default_str()->check(CLI::Range(1, 3));
  cmd->add_option("--points", *points, "Pressures tabulated over [0, max_pressure_kpa]")->capture_default_str()
      ->check(CLI::Range(2, 10000));
  cmd->callback([robot_path, spam, points] {
    const KinematicsModel model(io::loadRobotYaml(*robot_path));
    const auto coefficients = model.curvatureCoefficients(*spam - 1);
    nlohmann::json table = nlohmann::json::array();
    for (int k = 0; k < *points; ++k) {
      const double p_kpa = model.robot().limits.max_pressure_kpa * k / (*points - 1);
      Pressures p = Pressures::Zero();
      p[*spam - 1] = p_kpa;
      const ArcParameters arc = model.arcParameters(1.0, p);
      table.push_back({{"pressure_kpa", p_kpa},
                       {"curvature_per_m", coefficients.curvatureAt(p_kpa)},
                       {"theta_deg", arc.theta_rad * 180.0 / M_PI}});
    }
    printJson({{"spam", *spam},
               {"k1_per_m_kpa", coefficients.k1_per_m_kpa},
               {"k2_per_kpa", coefficients.k2_per_kpa},
               {"samples", table}});
  });
}

}  // namespace

void addKinematicsCommands(CLI::App& app) {
  CLI::App* kin = app.add_subcommand("kinematics", "Steering and growth kinematics (Sec. III)");
  kin->require_subcommand(1);
  addForwardKinematics(*kin);
  addJacobian(*kin);
  addWorkspace(*kin);
  addCurvature(*kin);
}

}  // namespace vine::cli
