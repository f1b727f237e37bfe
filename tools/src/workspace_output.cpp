#include "vine/tools/workspace_output.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "vine/demand.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/plot/figure.hpp"
#include "vine/tools/progress_bar.hpp"

namespace vine::tools {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Streams samples to `path`.tmp and renames on success, so a failed run leaves nothing.
class PointWriter {
 public:
  PointWriter(const std::string& path, std::uint64_t count)
      : path_(path), temporary_(path + ".tmp"), ply_(endsWith(path, ".ply")) {
    if (!ply_ && !endsWith(path, ".csv")) {
      throw InvalidInput("--output: '" + path + "' must end in .csv or .ply");
    }
    out_.open(temporary_, std::ios::binary | std::ios::trunc);
    if (!out_) throw InvalidInput(path + ": cannot open for writing");
    if (ply_) {
      out_ << "ply\nformat ascii 1.0\ncomment vine workspace (Eq. 32): tip positions [m]\n"
           << "element vertex " << count << "\nproperty double x\nproperty double y\n"
           << "property double z\nproperty double alpha\nend_header\n";
    } else {
      out_ << "alpha,p1_kpa,p2_kpa,p3_kpa,x_m,y_m,z_m\n";
    }
  }
  ~PointWriter() {
    if (!committed_) std::remove(temporary_.c_str());
  }

  void write(const std::vector<WorkspaceSample>& chunk) {
    buffer_.clear();
    for (const WorkspaceSample& s : chunk) {
      const Eigen::Vector3d& p = s.p_BaseTip_Base;
      if (ply_) {
        appendFields({p[0], p[1], p[2], s.alpha}, ' ');
      } else {
        appendFields({s.alpha, s.pressures_kpa[0], s.pressures_kpa[1], s.pressures_kpa[2], p[0],
                      p[1], p[2]},
                     ',');
      }
    }
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  }

  void commit() {
    out_.close();
    if (!out_ || std::rename(temporary_.c_str(), path_.c_str()) != 0) {
      throw InvalidInput(path_ + ": write failed");
    }
    committed_ = true;
  }

 private:
  void appendFields(std::initializer_list<double> values, char separator) {
    bool first = true;
    for (double v : values) {
      if (!first) buffer_.push_back(separator);
      first = false;
      io::appendNumber(buffer_, v);
    }
    buffer_.push_back('\n');
  }

  std::string path_, temporary_;
  bool ply_;
  std::ofstream out_;
  std::string buffer_;
  bool committed_ = false;
};

// Orthographic view from azimuth -60 deg, elevation 25 deg (close to Fig. 8a/b).
Eigen::Vector2d viewProjection(const Eigen::Vector3d& p) {
  const double az = -60.0 * M_PI / 180.0, el = 25.0 * M_PI / 180.0;
  const Eigen::Vector3d right(std::cos(az), std::sin(az), 0.0);
  const Eigen::Vector3d up = Eigen::Vector3d(-std::sin(el) * std::sin(az),
                                             std::sin(el) * std::cos(az), std::cos(el));
  return {right.dot(p), up.dot(p)};
}

void drawCloud(plot::Figure& figure, int row, const std::string& name,
               const std::vector<Eigen::Vector3d>& points, double length_m) {
  std::vector<double> view_x, view_y, view_z, section_x, section_z;
  const double band_m = 0.01 * length_m;  // |y| < 1% of the length counts as y = 0
  double z_min = HUGE_VAL, z_max = -HUGE_VAL;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector2d v = viewProjection(p);
    view_x.push_back(v[0]);
    view_y.push_back(v[1]);
    view_z.push_back(p[2]);
    z_min = std::min(z_min, p[2]);
    z_max = std::max(z_max, p[2]);
    if (std::abs(p[1]) < band_m) {
      section_x.push_back(p[0]);
      section_z.push_back(p[2]);
    }
  }
  figure.panel(row, 0, name + ": 3-D view", "view right [m]", "view up [m]", {}, {}, true)
      .colouredPoints(view_x, view_y, view_z, "tip z [m]", z_min, z_max, 1.5);
  figure.panel(row, 1, name + ": cross-section y = 0 (|y| < 1% of length)", "base x [m]", "base z [m]", {}, {}, true)
      .colouredPoints(section_x, section_z, section_z, "tip z [m]", z_min, z_max, 2.5);
}

std::vector<Eigen::Vector3d> samplePositions(const KinematicsModel& model,
                                             WorkspaceSweepOptions sweep) {
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(sweep.samples);
  sweepWorkspace(model, sweep, [&](const std::vector<WorkspaceSample>& chunk) {
    for (const WorkspaceSample& s : chunk) positions.push_back(s.p_BaseTip_Base);
  });
  return positions;
}

}  // namespace

void writeWorkspaceFigure(const KinematicsModel& model, const WorkspaceSweepOptions& sweep, const std::string& png_path) {
  const double alpha_max = model.robot().limits.alpha_max;
  const double length_m = alpha_max * model.robot().backbone.equilibrium_length_m;
  WorkspaceSweepOptions surface = sweep, volume = sweep;
  surface.samples = volume.samples = std::min<std::uint64_t>(sweep.samples, 400000);
  surface.fixed_alpha = true;
  surface.alpha = sweep.fixed_alpha ? sweep.alpha : alpha_max;
  volume.fixed_alpha = false;
  plot::Figure figure(2, 2);
  figure.title("Fig. 8: tip workspace of the " + io::formatNumber(length_m) + " m robot (base at the origin)");
  drawCloud(figure, 0, "steering surface at alpha = " + io::formatNumber(surface.alpha),
            samplePositions(model, surface), length_m);
  drawCloud(figure, 1, "workspace with growth", samplePositions(model, volume), length_m);
  figure.save(png_path);
}

void runWorkspaceCommand(const WorkspaceCommandOptions& o) {
  const KinematicsModel model(io::loadRobotYaml(o.robot_path));
  o.sweep.validate(model.robot().limits);
  if (!o.plot_path.empty() && !endsWith(o.plot_path, ".png")) {
    throw InvalidInput("--plot: '" + o.plot_path + "' must end in .png");
  }
  PointWriter writer(o.output_path, o.sweep.samples);
  ProgressBar progress(o.sweep.samples, o.progress);
  std::uint64_t done = 0;
  sweepWorkspace(model, o.sweep, [&](const std::vector<WorkspaceSample>& chunk) {
    writer.write(chunk);
    done += chunk.size();
    progress.update(done);
  });
  progress.finish();
  if (!o.plot_path.empty()) writeWorkspaceFigure(model, o.sweep, o.plot_path);
  writer.commit();
}

}  // namespace vine::tools
