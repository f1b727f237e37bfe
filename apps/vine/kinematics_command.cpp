// `vine kinematics fk | jacobian | workspace | curvature`: their options; the work is
// vine::tools' (kinematics_commands.hpp, workspace_output.hpp) and the model's.
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/demand.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/tools/kinematics_commands.hpp"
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
    if (*input == "-") return tools::forwardKinematicsStream(model, o->policy(), std::cin, std::cout);
    if (!input->empty()) return tools::forwardKinematicsBatch(model, o->policy(), *input, *output);
    const Pressures p = parsePressureList(o->pressures, "--pressures");
    model.checkJoints(o->alpha, p, o->policy());
    printJson(tools::forwardKinematicsJson(model, o->alpha, p));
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
    printJson(tools::curvatureTableJson(KinematicsModel(io::loadRobotYaml(*robot_path)), *spam, *points));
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
