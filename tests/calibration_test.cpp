// Calibration (Sec. V-A) and the curvature fits (Sec. V-B) on synthetic data from known robots:
// exact recovery modulo the two gauges, noise-floor errors, std devs that cover the truth,
// robust loss against outliers, registration alone, held angles, rank-deficiency warnings and
// bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "support/test_helpers.hpp"
#include "vine/calibration.hpp"
#include "vine/curvature_fit.hpp"
#include "vine/demand.hpp"

namespace vine {
namespace {

using testing::Sampler;

constexpr double kDeg = M_PI / 180.0;
// E|n| for n ~ N(0, sigma^2 I_3): sigma sqrt(8 / pi), the mean tip error of a perfect model.
const double kMeanNormPerSigma = std::sqrt(8.0 / M_PI);

// A non-symmetric truth near the paper's robot: lengths within 5%, stiffnesses within 30%,
// angles within 12 degrees of their nominal 90/210/330.
RobotParameters randomTruth(Sampler& s) {
  RobotParameters r = RobotParameters::paperDefault();
  r.backbone.equilibrium_length_m *= s.uniform(0.95, 1.05);
  r.backbone.axial_stiffness_n_per_m *= s.uniform(0.7, 1.3);
  r.backbone.bending_stiffness_nm_per_rad *= s.uniform(0.7, 1.3);
  for (SpamParameters& spam : r.spams) {
    spam.angle_rad += s.uniform(-12, 12) * kDeg;
    spam.equilibrium_length_m = r.backbone.equilibrium_length_m * s.uniform(0.82, 0.88);
    spam.stiffness_per_kpa_n_per_m *= s.uniform(0.7, 1.3);
  }
  return r;
}

RigidTransform randomTransform(Sampler& s) {
  RigidTransform t;
  const Eigen::Quaterniond q(s.uniform(-1, 1), s.uniform(-1, 1), s.uniform(-1, 1), s.uniform(-1, 1));
  t.R_TrackerBase = q.normalized().toRotationMatrix();
  t.p_TrackerBase_Tracker = Eigen::Vector3d(s.uniform(-1, 1), s.uniform(-1, 1), s.uniform(-1, 1));
  return t;
}

SyntheticData makeData(const RobotParameters& truth, const RigidTransform& t, int samples,
                       double noise_m, std::uint64_t seed, double primary_kpa = 6.9,
                       int outliers = 0) {
  SyntheticDataOptions o;
  o.random_samples = samples;
  o.primary_pressure_kpa = primary_kpa;
  o.noise_m = noise_m;
  o.outliers = outliers;
  o.seed = seed;
  return synthesizeTipSamples(truth, t, o);
}

// The fit expressed in the truth's gauge: stiffnesses scaled so that K matches, angles offset so
// that psi_1 matches, and the registration rotated back about base z by that offset
// (x = R p(psi) + t = R Rz(-delta) p(psi + delta) + t).
struct InTruthGauge {
  RobotParameters robot;
  RigidTransform base_in_tracker;
};

InTruthGauge inTruthGauge(const CalibrationResult& r, const RobotParameters& truth,
                          bool angle_gauge) {
  InTruthGauge g{r.robot, r.base_in_tracker};
  const double scale = truth.backbone.axial_stiffness_n_per_m / r.robot.backbone.axial_stiffness_n_per_m;
  g.robot.backbone.axial_stiffness_n_per_m *= scale;
  g.robot.backbone.bending_stiffness_nm_per_rad *= scale;
  const double delta = angle_gauge ? truth.spams[0].angle_rad - r.robot.spams[0].angle_rad : 0.0;
  for (SpamParameters& spam : g.robot.spams) {
    spam.stiffness_per_kpa_n_per_m *= scale;
    spam.angle_rad += delta;
  }
  g.base_in_tracker.R_TrackerBase =
      r.base_in_tracker.R_TrackerBase * Eigen::AngleAxisd(-delta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return g;
}

// Every fitted value, in slot order, as a vector (for relative comparisons).
Eigen::VectorXd robotValues(const RobotParameters& r) {
  Eigen::VectorXd v(12);
  v << r.backbone.equilibrium_length_m, r.spams[0].equilibrium_length_m, r.spams[1].equilibrium_length_m,
      r.spams[2].equilibrium_length_m, r.spams[0].stiffness_per_kpa_n_per_m,
      r.spams[1].stiffness_per_kpa_n_per_m, r.spams[2].stiffness_per_kpa_n_per_m,
      r.backbone.axial_stiffness_n_per_m, r.backbone.bending_stiffness_nm_per_rad, r.spams[0].angle_rad,
      r.spams[1].angle_rad, r.spams[2].angle_rad;
  return v;
}

void expectRecovered(const InTruthGauge& g, const RobotParameters& truth, const RigidTransform& t,
                     double relative) {
  const Eigen::VectorXd fitted = robotValues(g.robot), expected = robotValues(truth);
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(fitted[k] / expected[k], 1.0, relative) << "value " << k;
  }
  for (int k = 9; k < 12; ++k) {
    EXPECT_NEAR(std::remainder(fitted[k] - expected[k], 2 * M_PI), 0.0, relative) << "angle " << k;
  }
  EXPECT_MATRIX_NEAR(g.base_in_tracker.R_TrackerBase, t.R_TrackerBase, relative);
  EXPECT_MATRIX_NEAR(g.base_in_tracker.p_TrackerBase_Tracker, t.p_TrackerBase_Tracker, relative);
}

RobotParameters nominalLike(const RobotParameters& truth) {
  RobotParameters start = RobotParameters::paperDefault();
  start.backbone.diameter_m = truth.backbone.diameter_m;  // measured, not fitted
  return start;
}

std::map<std::string, std::string> fixedReasons(const CalibrationResult& r) {
  std::map<std::string, std::string> m;
  for (const FixedParameter& f : r.fixed) m[f.name] = f.reason;
  return m;
}

CalibrationOptions plainLeastSquares() {
  CalibrationOptions o;
  o.loss = RobustLoss::kNone;
  return o;
}

// ---- exact gauges (the reason for what calibration holds) ----

TEST(CalibrationGauges, StiffnessScaleAndAngleOffsetChangeNoTrackerPoint) {
  Sampler s(11);
  for (int trial = 0; trial < 50; ++trial) {
    const RobotParameters robot = randomTruth(s);
    const RigidTransform t = randomTransform(s);
    RobotParameters other = robot;
    const double scale = s.uniform(0.2, 5.0), delta = s.uniform(-1.0, 1.0);
    other.backbone.axial_stiffness_n_per_m *= scale;
    other.backbone.bending_stiffness_nm_per_rad *= scale;
    for (SpamParameters& spam : other.spams) {
      spam.stiffness_per_kpa_n_per_m *= scale;
      spam.angle_rad += delta;
    }
    RigidTransform other_t = t;
    other_t.R_TrackerBase = t.R_TrackerBase * Eigen::AngleAxisd(-delta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const SyntheticData data = makeData(robot, t, 10, 0.0, trial);
    const std::vector<double> errors = tipErrors(other, other_t, data.samples);
    EXPECT_LT(*std::max_element(errors.begin(), errors.end()), 1e-14);
  }
}

// ---- noise-free recovery ----

TEST(Calibration, NoiseFreeRecoveryModuloGaugesWithTrackerTransform) {
  Sampler s(1);
  for (int trial = 0; trial < 4; ++trial) {
    const RobotParameters truth = randomTruth(s);
    const RigidTransform t = randomTransform(s);
    const SyntheticData data = makeData(truth, t, 50, 0.0, 100 + trial);
    const CalibrationResult r = calibrate(nominalLike(truth), data.samples, CalibrationOptions());
    expectRecovered(inTruthGauge(r, truth, true), truth, t, 1e-6);
    EXPECT_LT(r.max_error_m, 1e-6);
    EXPECT_EQ(r.free_parameters, 16);
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
    const auto fixed = fixedReasons(r);
    EXPECT_EQ(fixed.size(), 3u);
    EXPECT_NE(fixed.at("backbone.axial_stiffness_n_per_m").find("gauge"), std::string::npos);
    EXPECT_NE(fixed.at("spams[0].angle_rad").find("gauge"), std::string::npos);
    EXPECT_EQ(fixed.count("backbone.diameter_m"), 1u);
    EXPECT_EQ(r.robot.backbone.axial_stiffness_n_per_m, nominalLike(truth).backbone.axial_stiffness_n_per_m);
  }
}

TEST(Calibration, NoiseFreeRecoveryWithoutPrimaryTrials) {
  Sampler s(2);
  const RobotParameters truth = randomTruth(s);
  const RigidTransform t = randomTransform(s);
  const SyntheticData data = makeData(truth, t, 50, 0.0, 7, /*primary_kpa=*/0.0);
  const CalibrationResult r = calibrate(nominalLike(truth), data.samples, CalibrationOptions());
  EXPECT_EQ(r.initialisation.angle_from_trials, (std::array<bool, 3>{false, false, false}));
  expectRecovered(inTruthGauge(r, truth, true), truth, t, 1e-6);
  EXPECT_LT(r.max_error_m, 1e-6);
}

TEST(Calibration, BaseFrameDataFitEveryAngleWithoutRegistration) {
  Sampler s(3);
  const RobotParameters truth = randomTruth(s);
  const SyntheticData data = makeData(truth, RigidTransform(), 40, 0.0, 8);
  CalibrationOptions o;
  o.register_tracker = false;
  const CalibrationResult r = calibrate(nominalLike(truth), data.samples, o);
  expectRecovered(inTruthGauge(r, truth, false), truth, RigidTransform(), 1e-6);
  EXPECT_EQ(r.free_parameters, 11);  // 12 robot values minus K
  EXPECT_EQ(r.initialisation.angle_from_trials, (std::array<bool, 3>{true, true, true}));
  const auto fixed = fixedReasons(r);
  EXPECT_EQ(fixed.count("spams[0].angle_rad"), 0u);  // no angle gauge without registration
  EXPECT_EQ(fixed.count("base_in_tracker"), 1u);
  EXPECT_EQ(r.base_in_tracker.R_TrackerBase, Eigen::Matrix3d::Identity());
}

// ---- sPAM angles: from primary-direction trials, or held ----

TEST(Calibration, PrimaryDirectionTrialsRescueASwappedSpamNumbering) {
  Sampler s(4);
  for (int trial = 0; trial < 3; ++trial) {
    RobotParameters truth = randomTruth(s);
    std::swap(truth.spams[1].angle_rad, truth.spams[2].angle_rad);  // numbered the other way round
    const RigidTransform t = randomTransform(s);
    const SyntheticData with_trials = makeData(truth, t, 50, 0.0, 20 + trial);
    const CalibrationResult r = calibrate(nominalLike(truth), with_trials.samples, CalibrationOptions());
    EXPECT_EQ(r.initialisation.angle_from_trials, (std::array<bool, 3>{false, true, true}));
    expectRecovered(inTruthGauge(r, truth, true), truth, t, 1e-6);
    EXPECT_LT(r.max_error_m, 1e-6);
    // Without the trials the same start ends in a local minimum.
    const SyntheticData without = makeData(truth, t, 50, 0.0, 20 + trial, /*primary_kpa=*/0.0);
    EXPECT_GT(calibrate(nominalLike(truth), without.samples, CalibrationOptions()).mean_error_m, 0.01);
  }
}

TEST(Calibration, InTheBaseFrameTheTrialsGiveTheAnglesDirectly) {
  Sampler s(24);
  RobotParameters truth = randomTruth(s);
  truth.spams[2].angle_rad -= 40 * kDeg;
  const SyntheticData data = makeData(truth, RigidTransform(), 40, 0.002, 24);
  CalibrationOptions o;
  o.register_tracker = false;
  const CalibrationResult r = calibrate(nominalLike(truth), data.samples, o);
  EXPECT_EQ(r.initialisation.angle_from_trials, (std::array<bool, 3>{true, true, true}));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.initialisation.robot.spams[i].angle_rad, truth.spams[i].angle_rad, 1.5 * kDeg) << i;
  }
}

TEST(Calibration, FixAnglesHoldsTheInitialAngles) {
  Sampler s(5);
  const RobotParameters truth = randomTruth(s);
  const RigidTransform t = randomTransform(s);
  const SyntheticData data = makeData(truth, t, 40, 0.0, 10);
  RobotParameters start = nominalLike(truth);
  for (int i = 0; i < 3; ++i) start.spams[i].angle_rad = truth.spams[i].angle_rad;
  CalibrationOptions o;
  o.fit_angles = false;
  const CalibrationResult r = calibrate(start, data.samples, o);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(r.robot.spams[i].angle_rad, truth.spams[i].angle_rad);
  // The angles fix the rotation about base z: no angle gauge, the transform is absolute.
  expectRecovered(inTruthGauge(r, truth, false), truth, t, 1e-6);
  EXPECT_EQ(r.free_parameters, 8 + 6);
  const auto fixed = fixedReasons(r);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NE(fixed.at("spams[" + std::to_string(i) + "].angle_rad").find("fix-angles"), std::string::npos);
  }
  // Held wrong angles cannot be fitted away: the error stays large.
  start.spams[1].angle_rad += 15 * kDeg;
  EXPECT_GT(calibrate(start, data.samples, o).mean_error_m, 1e-3);
}

// ---- registration alone ----

TEST(CalibrationRegistration, ClosedFormRecoversAnyRigidTransform) {
  Sampler s(6);
  for (int trial = 0; trial < 20; ++trial) {
    const RigidTransform t = randomTransform(s);
    std::vector<Eigen::Vector3d> p_Base, x_Tracker;
    for (int j = 0; j < 3 + trial; ++j) {
      p_Base.emplace_back(s.uniform(-0.3, 0.3), s.uniform(-0.3, 0.3), s.uniform(0, 0.5));
      x_Tracker.push_back(t.trackerFromBase(p_Base.back()));
    }
    const RigidTransform fitted = registerPointSets(p_Base, x_Tracker);
    EXPECT_MATRIX_NEAR(fitted.R_TrackerBase, t.R_TrackerBase, 1e-12);
    EXPECT_MATRIX_NEAR(fitted.p_TrackerBase_Tracker, t.p_TrackerBase_Tracker, 1e-12);
    EXPECT_NEAR(fitted.R_TrackerBase.determinant(), 1.0, 1e-12);  // a rotation, never a reflection
  }
  EXPECT_THROW(registerPointSets({Eigen::Vector3d::Zero()}, {Eigen::Vector3d::Zero()}), InvalidInput);
}

TEST(CalibrationRegistration, RegistrationAloneEqualsTheClosedFormLeastSquares) {
  Sampler s(7);
  const RobotParameters truth = randomTruth(s);
  const RigidTransform t = randomTransform(s);
  const SyntheticData data = makeData(truth, t, 30, 0.003, 11);
  CalibrationOptions o = plainLeastSquares();
  o.fit_robot = false;
  const CalibrationResult r = calibrate(truth, data.samples, o);
  // Plain least squares over a rigid transform alone is exactly the Kabsch/Umeyama problem.
  const KinematicsModel model(truth);
  std::vector<Eigen::Vector3d> p_Base, x_Tracker;
  for (const TipSample& sample : data.samples) {
    p_Base.push_back(model.tipPose(sample.alpha, sample.pressures_kpa).p_BaseTip_Base);
    x_Tracker.push_back(sample.x_tracker_m);
  }
  const RigidTransform closed_form = registerPointSets(p_Base, x_Tracker);
  EXPECT_MATRIX_NEAR(r.base_in_tracker.R_TrackerBase, closed_form.R_TrackerBase, 1e-9);
  EXPECT_MATRIX_NEAR(r.base_in_tracker.p_TrackerBase_Tracker, closed_form.p_TrackerBase_Tracker, 1e-9);
  EXPECT_EQ(r.free_parameters, 6);
  EXPECT_TRUE(r.parameters.empty());
  EXPECT_EQ(robotValues(r.robot), robotValues(truth));
  for (int a = 0; a < 3; ++a) {
    ASSERT_TRUE(r.rotation_std_rad[a] && r.translation_std_m[a]);
    EXPECT_GT(*r.translation_std_m[a], 0.0);
  }
  EXPECT_NEAR(r.mean_error_m / (0.003 * kMeanNormPerSigma), 1.0, 0.2);
}

// ---- noise: the noise floor and std devs that cover the truth ----

TEST(Calibration, NoisyMeanErrorIsAtTheNoiseFloor) {
  Sampler s(8);
  for (int trial = 0; trial < 3; ++trial) {
    const RobotParameters truth = randomTruth(s);
    const RigidTransform t = randomTransform(s);
    const double noise_m = 0.002;
    const SyntheticData data = makeData(truth, t, 50, noise_m, 200 + trial);
    const CalibrationResult r = calibrate(nominalLike(truth), data.samples, CalibrationOptions());
    const double floor_m = noise_m * kMeanNormPerSigma;
    // The fit absorbs p of 3N noise dimensions: slightly below the floor, never far above.
    EXPECT_GT(r.mean_error_m, 0.8 * floor_m);
    EXPECT_LT(r.mean_error_m, 1.1 * floor_m);
    EXPECT_NEAR(r.residual_std_m / noise_m, 1.0, 0.2);
    // And no better than the truth itself on the same data.
    const std::vector<double> true_errors = tipErrors(truth, t, data.samples);
    double true_mean = 0.0;
    for (double e : true_errors) true_mean += e / true_errors.size();
    EXPECT_LT(r.mean_error_m, true_mean);
  }
}

// Over many seeds each parameter (in the truth's gauge) lies within two reported std devs of
// the truth at least 90% of the time (95.4% for an exact Gaussian). Small problems, so fast.
TEST(Calibration, StdDevsCoverTheTruthOverManySeeds) {
  constexpr int kSeeds = 200;
  std::map<std::string, int> covered, counted;
  Sampler s(9);
  for (int seed = 0; seed < kSeeds; ++seed) {
    const RobotParameters truth = randomTruth(s);
    const RigidTransform t = randomTransform(s);
    const SyntheticData data = makeData(truth, t, 25, 0.002, 1000 + seed);
    RobotParameters start = nominalLike(truth);  // the gauge members at the truth
    start.backbone.axial_stiffness_n_per_m = truth.backbone.axial_stiffness_n_per_m;
    start.spams[0].angle_rad = truth.spams[0].angle_rad;
    const CalibrationResult r = calibrate(start, data.samples, plainLeastSquares());
    const Eigen::VectorXd expected = robotValues(truth);
    std::map<std::string, double> truth_by_name;
    const char* names[12] = {"backbone.equilibrium_length_m", "spams[0].equilibrium_length_m",
                             "spams[1].equilibrium_length_m", "spams[2].equilibrium_length_m",
                             "spams[0].stiffness_per_kpa_n_per_m", "spams[1].stiffness_per_kpa_n_per_m",
                             "spams[2].stiffness_per_kpa_n_per_m", "backbone.axial_stiffness_n_per_m",
                             "backbone.bending_stiffness_nm_per_rad", "spams[0].angle_rad",
                             "spams[1].angle_rad", "spams[2].angle_rad"};
    for (int k = 0; k < 12; ++k) truth_by_name[names[k]] = expected[k];
    ASSERT_EQ(r.parameters.size(), 10u);
    for (const ParameterEstimate& e : r.parameters) {
      ASSERT_TRUE(e.std_dev) << e.name;
      counted[e.name]++;
      covered[e.name] += std::abs(e.value - truth_by_name.at(e.name)) <= 2.0 * *e.std_dev;
    }
    // Registration: delta with R_fit exp([delta]x) = R_true, and the translation.
    const Eigen::AngleAxisd error(r.base_in_tracker.R_TrackerBase.transpose() * t.R_TrackerBase);
    const Eigen::Vector3d delta = error.angle() * error.axis();
    for (int a = 0; a < 3; ++a) {
      const std::string rot = "rotation[" + std::to_string(a) + "]";
      const std::string tra = "translation[" + std::to_string(a) + "]";
      counted[rot]++;
      counted[tra]++;
      covered[rot] += std::abs(delta[a]) <= 2.0 * *r.rotation_std_rad[a];
      covered[tra] += std::abs(r.base_in_tracker.p_TrackerBase_Tracker[a] - t.p_TrackerBase_Tracker[a]) <=
                      2.0 * *r.translation_std_m[a];
    }
  }
  EXPECT_EQ(counted.size(), 16u);
  for (const auto& [name, n] : counted) {
    const double fraction = static_cast<double>(covered[name]) / n;
    EXPECT_GE(fraction, 0.9) << name;
    EXPECT_EQ(n, kSeeds) << name;
    RecordProperty("coverage_" + name, std::to_string(fraction));
  }
}

TEST(Calibration, KnownNoiseWhitensTheResiduals) {
  Sampler s(10);
  const RobotParameters truth = randomTruth(s);
  const RigidTransform t = randomTransform(s);
  const SyntheticData data = makeData(truth, t, 40, 0.002, 12);
  const CalibrationResult scaled = calibrate(nominalLike(truth), data.samples, plainLeastSquares());
  CalibrationOptions o = plainLeastSquares();
  o.noise_m = 0.002;
  const CalibrationResult whitened = calibrate(nominalLike(truth), data.samples, o);
  // Same minimiser; std devs from the given sigma instead of the residual std.
  ASSERT_EQ(scaled.parameters.size(), whitened.parameters.size());
  for (std::size_t k = 0; k < scaled.parameters.size(); ++k) {
    EXPECT_NEAR(whitened.parameters[k].value, scaled.parameters[k].value,
                1e-6 * std::abs(scaled.parameters[k].value) + 1e-9);
    EXPECT_NEAR(*whitened.parameters[k].std_dev / *scaled.parameters[k].std_dev,
                0.002 / scaled.residual_std_m, 1e-5);
  }
  EXPECT_TRUE(whitened.warnings.empty());
  o.noise_m = 0.0002;  // ten times too small: said so
  const CalibrationResult wrong = calibrate(nominalLike(truth), data.samples, o);
  ASSERT_FALSE(wrong.warnings.empty());
  EXPECT_NE(wrong.warnings.back().find("far from the given noise"), std::string::npos);
}

// ---- outliers ----

double inlierMeanError(const CalibrationResult& r, const SyntheticData& data) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t j = 0; j < data.samples.size(); ++j) {
    if (std::find(data.outlier_indices.begin(), data.outlier_indices.end(), j) != data.outlier_indices.end()) continue;
    sum += r.errors_m[j];
    ++n;
  }
  return sum / n;
}

TEST(Calibration, RobustLossKeepsInliersAtTheNoiseFloorWhereLeastSquaresDoesNot) {
  Sampler s(12);
  const double noise_m = 0.002, floor_m = noise_m * kMeanNormPerSigma;
  for (int trial = 0; trial < 3; ++trial) {
    const RobotParameters truth = randomTruth(s);
    const RigidTransform t = randomTransform(s);
    const SyntheticData data = makeData(truth, t, 50, noise_m, 300 + trial, 6.9, /*outliers=*/5);
    ASSERT_EQ(data.outlier_indices.size(), 5u);
    const double plain = inlierMeanError(calibrate(nominalLike(truth), data.samples, plainLeastSquares()), data);
    EXPECT_GT(plain, 1.5 * floor_m) << "least squares is dragged by the outliers";
    for (RobustLoss loss : {RobustLoss::kHuber, RobustLoss::kCauchy}) {
      CalibrationOptions o;
      o.loss = loss;
      o.loss_scale_m = 0.005;
      const double robust = inlierMeanError(calibrate(nominalLike(truth), data.samples, o), data);
      EXPECT_LT(robust, 1.15 * floor_m) << "loss " << static_cast<int>(loss);
      EXPECT_GT(robust, 0.8 * floor_m);
    }
  }
}

// ---- holdout ----

TEST(Calibration, HoldoutIsDeterministicDisjointAndAtTheNoiseFloor) {
  Sampler s(13);
  const RobotParameters truth = randomTruth(s);
  const RigidTransform t = randomTransform(s);
  const SyntheticData data = makeData(truth, t, 60, 0.002, 13);
  CalibrationOptions o;
  o.holdout_fraction = 0.25;
  o.holdout_seed = 4;
  const CalibrationResult a = calibrate(nominalLike(truth), data.samples, o);
  const CalibrationResult b = calibrate(nominalLike(truth), data.samples, o);
  EXPECT_EQ(a.holdout_indices, b.holdout_indices);
  EXPECT_EQ(a.holdout_indices.size(), 16u);  // round(0.25 * 63)
  EXPECT_EQ(a.fit_indices.size() + a.holdout_indices.size(), data.samples.size());
  for (std::size_t j : a.holdout_indices) {
    EXPECT_EQ(std::count(a.fit_indices.begin(), a.fit_indices.end(), j), 0);
  }
  o.holdout_seed = 5;
  EXPECT_NE(calibrate(nominalLike(truth), data.samples, o).holdout_indices, a.holdout_indices);
  ASSERT_TRUE(a.holdout_mean_error_m);
  const double floor_m = 0.002 * kMeanNormPerSigma;
  EXPECT_GT(*a.holdout_mean_error_m, 0.7 * floor_m);
  EXPECT_LT(*a.holdout_mean_error_m, 1.4 * floor_m);
  EXPECT_FALSE(calibrate(nominalLike(truth), data.samples, CalibrationOptions()).holdout_mean_error_m);
}

// ---- what the data cannot identify ----

TEST(Calibration, AnSpamNeverPressurisedIsWarnedAndGetsNoStdDev) {
  Sampler s(14);
  const RobotParameters truth = randomTruth(s);
  const RigidTransform t = randomTransform(s);
  SyntheticData data = makeData(truth, t, 40, 0.0, 14, 0.0);
  for (TipSample& sample : data.samples) sample.pressures_kpa[2] = 0.0;
  const KinematicsModel model(truth);
  for (TipSample& sample : data.samples) {
    sample.x_tracker_m = t.trackerFromBase(model.tipPose(sample.alpha, sample.pressures_kpa).p_BaseTip_Base);
  }
  const CalibrationResult r = calibrate(nominalLike(truth), data.samples, CalibrationOptions());
  EXPECT_LT(r.max_error_m, 1e-6);  // the data are still fitted
  ASSERT_EQ(r.warnings.size(), 3u);  // k_3, l_3_eq, psi_3: three null directions
  for (const std::string& w : r.warnings) {
    EXPECT_NE(w.find("cannot identify"), std::string::npos) << w;
    EXPECT_NE(w.find("spams[2]"), std::string::npos) << w;
  }
  for (const ParameterEstimate& e : r.parameters) {
    EXPECT_EQ(e.std_dev.has_value(), e.name.find("spams[2]") == std::string::npos) << e.name;
  }
}

// ---- bad input ----

std::string calibrationError(const RobotParameters& robot, const std::vector<TipSample>& samples,
                             const CalibrationOptions& o = CalibrationOptions()) {
  try {
    calibrate(robot, samples, o);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationBadInput, EveryProblemIsNamed) {
  const RobotParameters robot = RobotParameters::paperDefault();
  const SyntheticData data = makeData(robot, RigidTransform(), 30, 0.0, 15);
  std::vector<TipSample> samples = data.samples;
  samples[2].pressures_kpa[1] = -1.0;
  EXPECT_EQ(calibrationError(robot, samples).rfind("sample 3: p2_kpa:", 0), 0u) << calibrationError(robot, samples);
  samples = data.samples;
  samples[4].x_tracker_m.y() = std::nan("");
  EXPECT_EQ(calibrationError(robot, samples).rfind("sample 5: y_m:", 0), 0u);
  samples = data.samples;
  samples[0].alpha = 0.0;
  EXPECT_EQ(calibrationError(robot, samples).rfind("sample 1: alpha:", 0), 0u);

  samples.assign(data.samples.begin(), data.samples.begin() + 15);  // 15 < 16 free parameters
  EXPECT_NE(calibrationError(robot, samples).find("15 samples"), std::string::npos);
  EXPECT_NE(calibrationError(robot, samples).find("16 free parameters"), std::string::npos);
  CalibrationOptions base_frame;
  base_frame.register_tracker = false;  // 11 free parameters: 15 samples are enough
  EXPECT_EQ(calibrationError(robot, samples, base_frame), "");

  samples.assign(40, data.samples[5]);
  EXPECT_NE(calibrationError(robot, samples).find("same pressures"), std::string::npos);
  for (std::size_t j = 0; j < samples.size(); ++j) samples[j].alpha = 0.5 + 0.01 * j;
  EXPECT_NE(calibrationError(robot, samples).find("same pressures"), std::string::npos)
      << "growth alone identifies no stiffness";

  RobotParameters invalid = robot;
  invalid.spams[1].equilibrium_length_m = 0.5;
  EXPECT_EQ(calibrationError(invalid, data.samples).rfind("spams[1].equilibrium_length_m", 0), 0u);

  CalibrationOptions o;
  o.noise_m = -1.0;
  EXPECT_EQ(calibrationError(robot, data.samples, o).rfind("noise_m", 0), 0u);
  o = CalibrationOptions();
  o.holdout_fraction = 1.0;
  EXPECT_EQ(calibrationError(robot, data.samples, o).rfind("holdout_fraction", 0), 0u);
  o = CalibrationOptions();
  o.loss_scale_m = 0.0;
  EXPECT_EQ(calibrationError(robot, data.samples, o).rfind("loss_scale_m", 0), 0u);
  o = CalibrationOptions();
  o.fit_robot = false;
  o.register_tracker = false;
  EXPECT_NE(calibrationError(robot, data.samples, o).find("nothing to fit"), std::string::npos);
}

// ---- synthetic data ----

TEST(CalibrationSyntheticData, SameSeedSameDataAndTheDocumentedShape) {
  const RobotParameters robot = RobotParameters::paperDefault();
  Sampler s(16);
  const RigidTransform t = randomTransform(s);
  const SyntheticData a = makeData(robot, t, 50, 0.002, 3, 6.9, 4);
  const SyntheticData b = makeData(robot, t, 50, 0.002, 3, 6.9, 4);
  ASSERT_EQ(a.samples.size(), 53u);
  for (std::size_t j = 0; j < a.samples.size(); ++j) {
    EXPECT_EQ(a.samples[j].x_tracker_m, b.samples[j].x_tracker_m);
    EXPECT_EQ(a.samples[j].pressures_kpa, b.samples[j].pressures_kpa);
  }
  EXPECT_EQ(a.samples[51].pressures_kpa, Pressures(0, 6.9, 0));  // primary-direction trials last
  EXPECT_EQ(a.outlier_indices.size(), 4u);
  EXPECT_TRUE(std::adjacent_find(a.outlier_indices.begin(), a.outlier_indices.end()) == a.outlier_indices.end());
  for (std::size_t j = 0; j < a.samples.size(); ++j) {
    const double moved = (a.samples[j].x_tracker_m - a.true_x_tracker_m[j]).norm();
    const bool outlier = std::count(a.outlier_indices.begin(), a.outlier_indices.end(), j) > 0;
    // Outliers move 5-15 cm plus noise; the rest by noise alone (below 6 sigma).
    EXPECT_EQ(moved > 0.03, outlier) << j << " moved " << moved;
    EXPECT_LT(moved, outlier ? 0.16 : 0.002 * 6) << j;
  }
  const SyntheticData c = makeData(robot, t, 50, 0.002, 4, 6.9, 4);
  EXPECT_NE(c.samples[0].x_tracker_m, a.samples[0].x_tracker_m);
}

// ---- Eq. 52 and growth trials (Sec. V-B) ----

TEST(CalibrationCurvatureFit, Eq52FitRecoversTheModelCoefficients) {
  Sampler s(17);
  for (int trial = 0; trial < 10; ++trial) {
    const KinematicsModel model(s.robot());
    const auto exact = model.curvatureCoefficients(trial % 3);
    std::vector<CurvatureSample> samples;
    for (double p : {0.5, 1.24, 3.83, 6.41, 9.0, 13.8}) samples.push_back({p, exact.curvatureAt(p)});
    const CurvatureFit fit = fitCurvatureCoefficients(samples);
    EXPECT_NEAR(fit.coefficients.k1_per_m_kpa / exact.k1_per_m_kpa, 1.0, 1e-8);
    EXPECT_NEAR(fit.coefficients.k2_per_kpa / exact.k2_per_kpa, 1.0, 1e-8);
    EXPECT_LT(fit.rms_error_per_m, 1e-9);
  }
}

TEST(CalibrationCurvatureFit, Eq52StdDevsCoverTheTruth) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const auto exact = model.curvatureCoefficients(0);
  SyntheticRandom noise(18);
  int covered_k1 = 0, covered_k2 = 0;
  constexpr int kSeeds = 200;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::vector<CurvatureSample> samples;
    for (int k = 1; k <= 8; ++k) {
      const double p = 13.8 * k / 8.0;
      samples.push_back({p, exact.curvatureAt(p) + 0.05 * noise.normal()});
    }
    const CurvatureFit fit = fitCurvatureCoefficients(samples);
    ASSERT_TRUE(fit.k1_std_per_m_kpa && fit.k2_std_per_kpa);
    covered_k1 += std::abs(fit.coefficients.k1_per_m_kpa - exact.k1_per_m_kpa) <= 2 * *fit.k1_std_per_m_kpa;
    covered_k2 += std::abs(fit.coefficients.k2_per_kpa - exact.k2_per_kpa) <= 2 * *fit.k2_std_per_kpa;
  }
  EXPECT_GE(covered_k1, 0.9 * kSeeds);
  EXPECT_GE(covered_k2, 0.9 * kSeeds);
}

TEST(CalibrationCurvatureFit, Eq52BadInput) {
  EXPECT_THROW(fitCurvatureCoefficients({{1, 1}, {2, 1.5}}), InvalidInput);  // 2 < 3 samples
  try {
    fitCurvatureCoefficients({{3, 1}, {3, 1.1}, {3, 0.9}, {0, 0}});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("nothing to identify"), std::string::npos);
  }
  try {
    fitCurvatureCoefficients({{1, 1}, {-2, 1.5}, {3, 2}});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("sample 2: pressure_kpa", 0), 0u) << e.what();
  }
}

TEST(CalibrationGrowthTrial, ConstantPressureGrowthHasTheEq52Curvature) {
  Sampler s(19);
  for (int trial = 0; trial < 10; ++trial) {
    const RobotParameters robot = randomTruth(s);
    const int spam = trial % 3;
    const double p = s.uniform(0.5, 13.8);
    const std::vector<GrowthTrialPoint> points = synthesizeGrowthTrial(robot, spam, p, 0.04, 0.0, 1);
    ASSERT_GE(points.size(), 5u);
    const GrowthTrialFit fit = fitGrowthTrialCurvature(points);
    // Growth invariance (Eqs. 25-26): the whole trial is one arc of curvature Eq. 52.
    const double expected = KinematicsModel(robot).curvatureCoefficients(spam).curvatureAt(p);
    EXPECT_NEAR(fit.curvature_per_m / expected, 1.0, 1e-9);
    EXPECT_LT(fit.rms_error_m, 1e-12);
  }
}

TEST(CalibrationGrowthTrial, NoisyTrialsAreCoveredAndTheArcIsSmoothAtZero) {
  const RobotParameters robot = RobotParameters::paperDefault();
  const double expected = KinematicsModel(robot).curvatureCoefficients(0).curvatureAt(3.83);
  int covered = 0;
  constexpr int kSeeds = 100;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const GrowthTrialFit fit = fitGrowthTrialCurvature(synthesizeGrowthTrial(robot, 0, 3.83, 0.04, 0.003, seed));
    ASSERT_TRUE(fit.curvature_std_per_m);
    covered += std::abs(fit.curvature_per_m - expected) <= 2 * *fit.curvature_std_per_m;
  }
  EXPECT_GE(covered, 0.9 * kSeeds);
  EXPECT_MATRIX_NEAR(constantCurvatureTip(0.0, 0.3), Eigen::Vector2d(0.3, 0.0), 0.0);
  EXPECT_MATRIX_NEAR(constantCurvatureTip(1e-9, 0.3), Eigen::Vector2d(0.3, 0.5e-9 * 0.09), 1e-18);
  const double k = 2.0, L = 0.5;
  EXPECT_MATRIX_NEAR(constantCurvatureTip(k, L), Eigen::Vector2d(std::sin(k * L) / k, (1 - std::cos(k * L)) / k), 1e-15);
  EXPECT_THROW(fitGrowthTrialCurvature({{0.1, {0.1, 0.0}}}), InvalidInput);
  EXPECT_THROW(fitGrowthTrialCurvature({{0.1, {0.1, 0.0}}, {-0.2, {0.2, 0.0}}}), InvalidInput);
}

}  // namespace
}  // namespace vine
