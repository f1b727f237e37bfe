#include "vine/tools/kinematics_commands.hpp"

#include <cmath>
#include <iostream>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/tools/json_support.hpp"

namespace vine::tools {
namespace {

const std::vector<std::string> kBatchInputColumns = {"alpha", "p1_kpa", "p2_kpa", "p3_kpa"};
constexpr const char* kBatchOutputHeader = "alpha,p1_kpa,p2_kpa,p3_kpa,phi_rad,theta_rad,length_m,x_m,y_m,z_m\n";

// One input row (alpha, p1, p2, p3) checked against the limits, the message naming where:line.
void checkRow(const KinematicsModel& model, LimitPolicy policy, const double* row, const std::string& where,
              std::size_t line) {
  try {
    model.checkJoints(row[0], {row[1], row[2], row[3]}, policy);
  } catch (const InvalidInput& e) {
    throw InvalidInput(where + ":" + std::to_string(line) + ": " + e.what());
  }
}

void appendOutputRow(const KinematicsModel& model, const double* row, std::string& out) {
  const double alpha = row[0];
  const Pressures p(row[1], row[2], row[3]);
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

}  // namespace

nlohmann::json forwardKinematicsJson(const KinematicsModel& model, double alpha, const Pressures& p) {
  const ArcParameters arc = model.arcParameters(alpha, p);
  const TipPose pose = model.tipPose(alpha, p);
  return {{"phi_rad", arc.phi_rad},
          {"theta_rad", arc.theta_rad},
          {"length_m", arc.length_m},
          {"spam_lengths_m", arc.spam_lengths_m},
          {"tip_position_m", vectorJson(pose.p_BaseTip_Base)},
          {"tip_rotation", matrixRowsJson(pose.R_BaseTip)}};
}

void forwardKinematicsBatch(const KinematicsModel& model, LimitPolicy policy, const std::string& input_path,
                            const std::string& output_path) {
  const io::NumericTable table = io::readNumericCsv(input_path, kBatchInputColumns);
  const std::size_t width = kBatchInputColumns.size();
  for (std::size_t r = 0; r < table.rows(); ++r) {
    checkRow(model, policy, &table.values[r * width], input_path, table.line_numbers[r]);
  }
  std::string out = kBatchOutputHeader;
  out.reserve(out.size() + table.rows() * 200);
  for (std::size_t r = 0; r < table.rows(); ++r) appendOutputRow(model, &table.values[r * width], out);
  io::writeTextFileAtomically(output_path, out);
}

void forwardKinematicsStream(const KinematicsModel& model, LimitPolicy policy, std::istream& in, std::ostream& out) {
  io::NumericCsvLineParser parser("stdin", kBatchInputColumns);
  std::string line, row_text;
  std::vector<double> row;
  if (!std::getline(in, line)) throw InvalidInput("stdin: empty (expected the header alpha,p1_kpa,p2_kpa,p3_kpa)");
  parser.parseLine(line, row);
  out << kBatchOutputHeader << std::flush;
  while (std::getline(in, line)) {
    row.clear();
    if (!parser.parseLine(line, row)) continue;
    checkRow(model, policy, row.data(), "stdin", parser.lineNumber());
    row_text.clear();
    appendOutputRow(model, row.data(), row_text);
    out << row_text << std::flush;
  }
}

nlohmann::json curvatureTableJson(const KinematicsModel& model, int spam, int points) {
  if (spam < 1 || spam > 3) throw InvalidInput("--spam: must be 1, 2 or 3");
  if (points < 2) throw InvalidInput("--points: must be >= 2");
  const auto coefficients = model.curvatureCoefficients(spam - 1);
  nlohmann::json table = nlohmann::json::array();
  for (int k = 0; k < points; ++k) {
    const double p_kpa = model.robot().limits.max_pressure_kpa * k / (points - 1);
    Pressures p = Pressures::Zero();
    p[spam - 1] = p_kpa;
    const ArcParameters arc = model.arcParameters(1.0, p);
    table.push_back({{"pressure_kpa", p_kpa},
                     {"curvature_per_m", coefficients.curvatureAt(p_kpa)},
                     {"theta_deg", arc.theta_rad / kRadPerDeg}});
  }
  return {{"spam", spam},
          {"k1_per_m_kpa", coefficients.k1_per_m_kpa},
          {"k2_per_kpa", coefficients.k2_per_kpa},
          {"samples", table}};
}

}  // namespace vine::tools
