// The deformed mechanism over time for ParaView: a VTK XML PolyData file (.vtp) per frame in the
// folder NAME/ and the collection NAME.pvd that lists them with their time values (ParaView opens
// NAME.pvd directly and plays it as an animation).
//
// Each frame holds, at the configuration q of that time:
//   - every beam's centre line as a polyline, sampled at 4 points per element (the frames body@S
//     of the model: the same positions as the model's outputs);
//   - every rigid body's reference point and named points, every point mass, and every joint (at its
//     frame b) as vertices;
//   - point data `deflection`: the position at q minus the position at the rigid configuration
//     ρ(θ) of the same θ (bodies undeformed, joints closed): the elastic deflection, which
//     ParaView's "Warp By Vector" magnifies (scale factor k − 1 shows it k times);
//   - cell data `part`: the index of the body (in input order), or the number of bodies plus the
//     joint's index.
// The files are written to a temporary folder and moved in place by commit(): a run that fails
// leaves nothing, and an earlier series of the same name stays as it was.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "common/mechanism/mechanism.hpp"
#include "common/output_file.hpp"

namespace gmp {

class ParaviewSeries {
 public:
  /// Writes every `every`-th step (every ≥ 1) to `pvd_path` (which must end in .pvd).
  /// @throws gmp::InputError if the path is not a .pvd file or its folder cannot be written.
  ParaviewSeries(const Mechanism& model, const std::string& pvd_path, long every);
  ~ParaviewSeries();
  ParaviewSeries(const ParaviewSeries&) = delete;
  ParaviewSeries& operator=(const ParaviewSeries&) = delete;

  /// Whether step `step` gets a frame (a multiple of `every`).
  bool due(long step) const { return step % every_ == 0; }
  /// The rigid configuration ρ(θ) at the rigid coordinates θ (kinematics.hpp), by Newton from the
  /// last one asked for (the initial pose at first).
  const Eigen::VectorXd& rigid(const Eigen::VectorXd& theta);
  /// The rigid coordinates' values in q.
  Eigen::VectorXd coordinates(const Eigen::VectorXd& q) const;
  /// Step `step` at time t: writes a frame if it is due. q is the configuration, rigid the rigid
  /// configuration ρ(θ) at the same rigid coordinates.
  void add(long step, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& rigid);
  /// Moves the frames in place and writes the .pvd. @throws gmp::Error on I/O failure.
  void commit();
  long frames() const { return static_cast<long>(times_.size()); }

 private:
  const Mechanism& model_;
  std::string pvd_path_, folder_, tmp_folder_, folder_name_;
  long every_;
  std::vector<std::string> points_;      ///< the frames whose positions are the points
  std::vector<int> point_part_;          ///< the part of each point
  std::vector<int> verts_;               ///< the points that no polyline holds: vertex cells
  std::vector<std::vector<int>> lines_;  ///< polylines (point indices), one per beam
  std::vector<int> line_part_;
  std::vector<double> times_;
  std::vector<std::string> files_;
  bool committed_ = false;
  Eigen::VectorXd z_, rho_;  ///< the last rigid configuration's poses and ρ
};

}  // namespace gmp
