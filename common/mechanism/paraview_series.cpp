#include "common/mechanism/paraview_series.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "common/error.hpp"
#include "common/kinematics.hpp"

namespace gmp {

namespace fs = std::filesystem;

namespace {

/// The frame name of body `body` at arc length s ("rod@0.15").
std::string at(const std::string& body, double s) {
  char b[64];
  std::snprintf(b, sizeof b, "@%.17g", s);
  return body + b;
}

}  // namespace

ParaviewSeries::ParaviewSeries(const Mechanism& model, const std::string& pvd_path, long every)
    : model_(model), pvd_path_(pvd_path), every_(every) {
  const fs::path p(pvd_path);
  if (p.extension() != ".pvd")
    throw InputError(pvd_path + ": a ParaView series must be a .pvd file");
  if (every < 1) throw InputError(pvd_path + ": the frame interval must be at least one step");
  folder_name_ = p.stem().string();
  folder_ = (p.parent_path() / folder_name_).string();
  tmp_folder_ = folder_ + ".tmp." + std::to_string(getpid());
  std::error_code ec;
  fs::remove_all(tmp_folder_, ec);
  if (!fs::create_directory(tmp_folder_, ec))
    throw InputError(pvd_path + ": cannot create the frames' folder " + tmp_folder_ + " (" +
                     ec.message() + ")");

  // The points and cells, in the input's order of bodies and joints.
  const MechanismSpec& spec = model.spec();
  const int nb = static_cast<int>(spec.bodies.size());
  for (int b = 0; b < nb; ++b) {
    const BodySpec& body = spec.bodies[b];
    switch (body.type) {
      case BodySpec::Type::beam: {
        const int samples = 4 * body.section.elements;
        std::vector<int> line;
        for (int j = 0; j <= samples; ++j) {
          line.push_back(static_cast<int>(points_.size()));
          points_.push_back(at(body.name, body.section.length * j / samples));
          point_part_.push_back(b);
        }
        lines_.push_back(line);
        line_part_.push_back(b);
        break;
      }
      case BodySpec::Type::rigid:
        points_.push_back(body.name), point_part_.push_back(b);
        for (const auto& named : body.points)
          points_.push_back(body.name + "." + named.first), point_part_.push_back(b);
        break;
      case BodySpec::Type::point_mass:
        points_.push_back(body.name), point_part_.push_back(b);
        break;
    }
  }
  // A joint at its frame b, unless b is a whole beam (a sliding joint): then at its guide, frame a.
  auto is_beam = [&](const std::string& frame) {
    for (const BodySpec& body : spec.bodies)
      if (body.name == frame && body.type == BodySpec::Type::beam) return true;
    return false;
  };
  for (size_t j = 0; j < spec.joints.size(); ++j) {
    const JointSpec& joint = spec.joints[j];
    points_.push_back(is_beam(joint.b) ? joint.a : joint.b),
        point_part_.push_back(nb + static_cast<int>(j));
  }
  // Vertices: the points that no polyline holds.
  std::vector<bool> on_line(points_.size(), false);
  for (const auto& l : lines_)
    for (int i : l) on_line[i] = true;
  for (size_t i = 0; i < points_.size(); ++i)
    if (!on_line[i]) verts_.push_back(static_cast<int>(i));
}

ParaviewSeries::~ParaviewSeries() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_folder_, ec);
  }
}

const Eigen::VectorXd& ParaviewSeries::rigid(const Eigen::VectorXd& theta) {
  if (z_.size() == 0) model_.initial_pose(z_);
  const RigidConfiguration r = rigid_configuration(model_, theta, z_, 0, 1e-13, false);
  z_ = r.z, rho_ = r.q;
  return rho_;
}

Eigen::VectorXd ParaviewSeries::coordinates(const Eigen::VectorXd& q) const {
  const std::vector<RigidCoordinate> c = model_.rigid_coordinates();
  Eigen::VectorXd theta(c.size());
  for (size_t i = 0; i < c.size(); ++i) theta(i) = q(c[i].dof);
  return theta;
}

void ParaviewSeries::add(long step, double t, const Eigen::VectorXd& q,
                         const Eigen::VectorXd& rigid) {
  if (!due(step)) return;
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06ld.vtp", static_cast<long>(times_.size()));
  const std::string path = tmp_folder_ + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(path + ": cannot be written");
  const std::vector<int>& verts = verts_;
  std::fprintf(
      f,
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n"
      "<PolyData>\n<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
      "format=\"ascii\">%.17g</DataArray></FieldData>\n"
      "<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"%zu\" "
      "NumberOfStrips=\"0\" "
      "NumberOfPolys=\"0\">\n",
      t, points_.size(), verts.size(), lines_.size());
  std::vector<Eigen::Vector2d> x(points_.size()), d(points_.size());
  for (size_t i = 0; i < points_.size(); ++i) {
    x[i] = model_.frame_position(points_[i], q);
    d[i] = x[i] - model_.frame_position(points_[i], rigid);
  }
  std::fprintf(f,
               "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (const auto& p : x) std::fprintf(f, "%.17g %.17g 0\n", p.x(), p.y());
  std::fprintf(f,
               "</DataArray></Points>\n<PointData Vectors=\"deflection\">"
               "<DataArray type=\"Float64\" Name=\"deflection\" NumberOfComponents=\"3\" "
               "format=\"ascii\">\n");
  for (const auto& p : d) std::fprintf(f, "%.17g %.17g 0\n", p.x(), p.y());
  std::fprintf(f,
               "</DataArray></PointData>\n<CellData Scalars=\"part\"><DataArray type=\"Int32\" "
               "Name=\"part\" "
               "format=\"ascii\">\n");
  for (int i : verts) std::fprintf(f, "%d\n", point_part_[i]);  // cells: vertices first, then lines
  for (int part : line_part_) std::fprintf(f, "%d\n", part);
  std::fprintf(f, "</DataArray></CellData>\n");
  auto cells = [&](const char* tag, const std::vector<std::vector<int>>& c) {
    std::fprintf(f, "<%s><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n", tag);
    for (const auto& cell : c)
      for (int i : cell) std::fprintf(f, "%d ", i);
    std::fprintf(f, "\n</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
    size_t offset = 0;
    for (const auto& cell : c) std::fprintf(f, "%zu ", offset += cell.size());
    std::fprintf(f, "\n</DataArray></%s>\n", tag);
  };
  std::vector<std::vector<int>> vert_cells;
  for (int i : verts) vert_cells.push_back({i});
  cells("Verts", vert_cells);
  cells("Lines", lines_);
  std::fprintf(f, "</Piece>\n</PolyData>\n</VTKFile>\n");
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw Error(path + ": write error");
  times_.push_back(t);
  files_.push_back(name);
}

void ParaviewSeries::commit() {
  GMP_VERIFY(!committed_, pvd_path_ << ": series committed twice");
  OutputFile pvd(pvd_path_);
  std::fprintf(pvd.stream(),
               "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
               "byte_order=\"LittleEndian\">\n<Collection>\n");
  for (size_t i = 0; i < times_.size(); ++i)
    std::fprintf(pvd.stream(),
                 "  <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"%s/%s\"/>\n",
                 times_[i], folder_name_.c_str(), files_[i].c_str());
  std::fprintf(pvd.stream(), "</Collection>\n</VTKFile>\n");
  std::error_code ec;
  fs::remove_all(folder_, ec);
  fs::rename(tmp_folder_, folder_, ec);
  if (ec)
    throw Error(pvd_path_ + ": moving the frames to " + folder_ + " failed (" + ec.message() + ")");
  committed_ = true;
  pvd.commit();
}

}  // namespace gmp
