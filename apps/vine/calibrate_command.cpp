// `vine calibrate` (Sec. V-A: robot model and tracker registration from measured tips),
// `vine calibrate curvature` (Eq. 52, Fig. 14), `vine calibrate growth` (curvature of growth
// trials at constant pressure, Fig. 15) and `vine calibrate synthesize` (the synthetic set in
// data/calibration/): their options; the work is vine::tools' (tools/include/vine/tools/calibrate.hpp).
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/calibrate.hpp"

namespace vine::cli {
namespace {

void addCalibrateOptions(CLI::App& cmd, tools::CalibrateOptions& o, double& noise_m) {
  cmd.add_option("--robot", o.robot_path, "Initial robot YAML (config/robot.yaml schema)");
  cmd.add_option("--data", o.data_path,
                 "Samples CSV: alpha,p1_kpa,p2_kpa,p3_kpa,x_m,y_m,z_m (tip in the tracker frame)");
  cmd.add_option("--output", o.output_path, "Fitted robot YAML (written only on success)");
  cmd.add_option("--report", o.report_dir, "Folder for tips.png (Fig. 13), errors.png, calibration.json");
  cmd.add_flag("--base-frame", o.base_frame, "Data already in the base frame: no registration");
  cmd.add_flag("--fix-angles", o.fix_angles, "Keep the sPAM angles of the initial robot");
  cmd.add_flag("--registration-only", o.registration_only,
               "Fit the tracker registration alone, holding the robot");
  cmd.add_option("--loss", o.loss, "Robust loss: huber, cauchy or none")->capture_default_str();
  cmd.add_option("--loss-scale-m,--loss-scale", o.loss_scale_m,
                 "Residual norm [m] where the robust loss leaves the quadratic")->capture_default_str();
  cmd.add_option("--holdout", o.holdout, "Share of samples held out of the fit, in [0, 1)")
      ->capture_default_str();
  cmd.add_option("--seed", o.seed, "Seed of the holdout split")->capture_default_str();
  cmd.add_option("--noise-m", noise_m, "Known tracker noise (1 sigma per axis) [m]: whitens the residuals");
  cmd.add_option("--max-iterations", o.max_iterations, "Solver iteration limit")->capture_default_str();
}

void addCurvature(CLI::App& parent) {
  auto o = std::make_shared<tools::CurvatureOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "curvature", "Fit Eq. 52 (curvature = k1 p / (k2 p + 1)) to measured curvatures (Fig. 14)");
  cmd->add_option("--data", o->data_path, "CSV with header pressure_kpa,curvature_per_m")->required();
  cmd->add_option("--plot", o->plot_path, "PNG of Fig. 14: measurements and the fitted curve");
  cmd->add_option("--robot", o->robot_path, "Also draw the curve this robot file predicts");
  cmd->add_option("--spam", o->spam, "The sPAM (1..3) of the trials, for --robot")
      ->capture_default_str()->check(CLI::Range(1, 3));
  cmd->callback([o] { printJson(tools::runCurvature(*o)); });
}

void addGrowth(CLI::App& parent) {
  auto o = std::make_shared<tools::GrowthOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "growth", "Curvature of growth trials at constant pressure from tip positions over length "
                "(Fig. 15); one trial per distinct pressure");
  cmd->add_option("--data", o->data_path,
                  "CSV with header pressure_kpa,length_m,x_m,y_m: tip in the plane of bending, base "
                  "at the origin, growth starting along +x")->required();
  cmd->add_option("--output", o->output_path, "CSV pressure_kpa,curvature_per_m (the input of "
                                             "`vine calibrate curvature`)");
  cmd->add_option("--plot", o->plot_path, "PNG of Fig. 15: deflection against length");
  cmd->callback([o] { printJson(tools::runGrowth(*o)); });
}

// The synthesize command's list options, parsed into the library's options.
struct SynthesizeLists {
  std::string rotation_vector_deg = "25,-40,130";
  std::string translation_m = "0.35,-0.2,0.55";
  bool base_frame = false;
  std::string growth_pressures_kpa = "1.241,3.827,6.412,8.998";  // 0.18 ... 1.305 psi
};

void applyLists(const SynthesizeLists& lists, tools::SynthesizeCalibrationOptions& o) {
  if (!lists.base_frame) {
    const std::vector<double> w = parseNumberList(lists.rotation_vector_deg, "--tracker-rotation-vector-deg",
                                                  {"x", "y", "z"}, "a rotation vector X,Y,Z in degrees");
    o.base_in_tracker.R_TrackerBase = tools::rotationFromVectorDeg(Eigen::Vector3d(w[0], w[1], w[2]));
    const std::vector<double> p = parseNumberList(lists.translation_m, "--tracker-translation-m", {"x", "y", "z"},
                                                  "a translation X,Y,Z in metres");
    o.base_in_tracker.p_TrackerBase_Tracker = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  o.growth_pressures_kpa = parseNumberList(lists.growth_pressures_kpa, "--growth-pressures-kpa");
}

void addSynthesize(CLI::App& parent) {
  auto o = std::make_shared<tools::SynthesizeCalibrationOptions>();
  auto lists = std::make_shared<SynthesizeLists>();
  o->data.primary_pressure_kpa = 6.9;
  o->data.noise_m = 0.002;
  o->data.outliers = 3;
  CLI::App* cmd = parent.add_subcommand(
      "synthesize", "Synthetic calibration data from a known robot: samples.csv (random triples, "
                    "primary-direction trials, noise, outliers), growth_trials.csv, truth.json");
  cmd->add_option("--robot", o->robot_path, "The true robot YAML")->required();
  cmd->add_option("--output-dir", o->output_dir, "Folder for the three files")->required();
  cmd->add_option("--samples", o->data.random_samples, "Random pressure triples")->capture_default_str();
  cmd->add_option("--primary-pressure-kpa", o->data.primary_pressure_kpa,
                  "Pressure of the three primary-direction trials (0: none)")->capture_default_str();
  cmd->add_option("--alpha", o->data.alpha, "Growth of every sample")->capture_default_str();
  cmd->add_option("--noise-m", o->data.noise_m, "Tracker noise, 1 sigma per axis [m]")->capture_default_str();
  cmd->add_option("--outliers", o->data.outliers, "Random samples moved by 5-15 cm")->capture_default_str();
  cmd->add_option("--seed", o->data.seed, "Random seed")->capture_default_str();
  cmd->add_option("--tracker-rotation-vector-deg", lists->rotation_vector_deg,
                  "R_TrackerBase as a rotation vector [deg]")->capture_default_str();
  cmd->add_option("--tracker-translation-m", lists->translation_m, "p_TrackerBase_Tracker [m]")
      ->capture_default_str();
  cmd->add_flag("--base-frame", lists->base_frame, "Samples in the base frame (identity registration)");
  cmd->add_option("--growth-pressures-kpa", lists->growth_pressures_kpa,
                  "One growth trial per pressure")->capture_default_str();
  cmd->add_option("--growth-spam", o->growth_spam, "The sPAM of the growth trials (1..3)")
      ->capture_default_str()->check(CLI::Range(1, 3));
  cmd->add_option("--growth-step-m", o->growth_step_m, "Length between tip positions")->capture_default_str();
  cmd->add_option("--growth-noise-m", o->growth_noise_m, "Tip position noise of the growth trials")
      ->capture_default_str();
  cmd->callback([o, lists] {
    applyLists(*lists, *o);
    tools::runSynthesizeCalibration(*o);
  });
}

}  // namespace

void addCalibrateCommands(CLI::App& app) {
  auto o = std::make_shared<tools::CalibrateOptions>();
  auto noise_m = std::make_shared<double>(0.0);
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Fit the robot model and the tracker registration to measured tips (Sec. V-A, "
                   "Ceres); subcommands for curvature (Sec. V-B) and synthetic data");
  cmd->require_subcommand(0, 1);
  addCalibrateOptions(*cmd, *o, *noise_m);
  addCurvature(*cmd);
  addGrowth(*cmd);
  addSynthesize(*cmd);
  cmd->callback([o, noise_m, cmd] {
    if (!cmd->get_subcommands().empty()) return;  // a subcommand ran instead
    if (cmd->count("--noise-m") > 0) o->noise_m = *noise_m;
    printJson(tools::runCalibrate(*o));
  });
}

}  // namespace vine::cli
