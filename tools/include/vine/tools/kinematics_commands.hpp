#pragma once
// The work of `vine kinematics fk | curvature` (apps/vine/kinematics_command.cpp holds their
// options; `workspace` is workspace_output.hpp's): forward kinematics (Eqs. 32-33) of one
// configuration as JSON, of a CSV batch, or of a stream answered row by row, and Eq. 52's
// curvature coefficients with a table over pressure. Joints are checked with the model's
// limits (`policy`); bad rows throw vine::InvalidInput naming the file (or "stdin") and line.
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

#include "vine/kinematics.hpp"

namespace vine::tools {

/// The arc parameters and the tip pose of one configuration.
nlohmann::json forwardKinematicsJson(const KinematicsModel& model, double alpha, const Pressures& p);

/// Input CSV alpha,p1_kpa,p2_kpa,p3_kpa; output adds phi_rad,theta_rad,length_m,x_m,y_m,z_m.
/// Every row is read and checked before anything is computed or written.
void forwardKinematicsBatch(const KinematicsModel& model, LimitPolicy policy, const std::string& input_path,
                            const std::string& output_path);

/// The same over a stream: the output header at once, then one output row per input row,
/// flushed as it is read, for a caller that asks as it goes (vine_tools' model shapes in
/// `vine export` and the Foxglove bridge). A bad row ends the stream, naming "stdin" and its line.
void forwardKinematicsStream(const KinematicsModel& model, LimitPolicy policy, std::istream& in, std::ostream& out);

/// Eq. 52's k1, k2 for sPAM `spam` (1..3) and the curvature and bend at `points` pressures over
/// [0, max_pressure_kpa].
nlohmann::json curvatureTableJson(const KinematicsModel& model, int spam, int points);

}  // namespace vine::tools
