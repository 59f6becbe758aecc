// gmp-build's driver (build_mechanism.hpp): the steps of build_steps.hpp, in order.
#include "builder/build_mechanism.hpp"

#include "builder/build_steps.hpp"
#include "common/error.hpp"
#include "common/mechanism/mechanism_input.hpp"

namespace gmp {

namespace {

/// Refuses a grid that excludes where the geometry puts a coordinate at t = 0 (the scenario's
/// start): the database could not even start its own scenario.
void check_start_in_grid(const MechanismSpec& spec) {
  const ReductionSpec& red = spec.reduction;
  const Scenario scenario = Mechanism(spec).scenario();
  const size_t S = scenario.coordinates.size();
  for (size_t i = 0; i < S && i < red.axes.size(); ++i) {
    const AxisSpec& x = red.axes[i];
    if (x.periodic || x.invariant) continue;  // every θ is on the grid
    const Scenario::Coordinate& c = scenario.coordinates[i];
    const double lo = x.range[0], hi = x.range[1];
    if (c.start >= lo && c.start <= hi) continue;
    const std::string key = S == 1 ? "reduction.range" : "reduction.grid." + c.name + ".range";
    throw InputError(spec.path + ": " + key + ": coordinate " + c.name + " starts at " +
                     toml_input::fmt(c.start) + " (where the geometry puts it at t = 0), outside " +
                     "the grid [" + toml_input::fmt(lo) + ", " + toml_input::fmt(hi) +
                     "]: widen the range to include it");
  }
}

}  // namespace

MechanismSpec check_mechanism_build(const MechanismBuild& b) {
  MechanismSpec spec = read_mechanism(b.input, b.sets);
  const ReductionSpec& red = spec.reduction;
  if (!red.present)
    throw InputError(
        b.input +
        ": no [reduction] section: gmp-build needs grid_points, eigenmodes and a range "
        "(or periodic = true)");
  if (spec.coordinates.size() > 1) {  // a tensor grid: what it does not do yet
    const std::string what =
        b.input + ": with " + std::to_string(spec.coordinates.size()) + " rigid coordinates ";
    if (b.breaks == MechanismBuild::Breaks::split || b.grid_points > 0)
      throw InputError(
          what +
          "the grid is each coordinate's [reduction.grid.NAME] (--split-nodes and --grid-points "
          "are for one coordinate; --refine-tol refines each axis)");
    if (red.eigen_frequency_max > 0)
      throw InputError(
          what + "reduction.eigen_frequency_max is not supported yet: give reduction.eigenmodes");
    if (red.basis != ReductionSpec::Basis::gmp)
      throw InputError(what +
                       "reduction.basis must be \"gmp\" (the fixed basis is for one coordinate)");
    if (red.participation == ReductionSpec::Participation::paths)
      throw InputError(
          what +
          "reduction.participation must be \"none\" (the choice by participation turns veering "
          "pairs, for one coordinate only)");
    if (red.stress_stiffening && red.prestress != ReductionSpec::Prestress::stress)
      throw InputError(
          what +
          "stress stiffening takes the stress part alone: set reduction.prestress = \"stress\" "
          "(or stress_stiffening = false)");
  }
  if (!spec.force_elements.empty())
    throw InputError(b.input +
                     ": force elements between bodies are not reduced yet for mechanisms");
  if (b.breaks == MechanismBuild::Breaks::split) {
    const RigidCoordinate c = Mechanism(spec).rigid_coordinates().at(0);
    if (red.periodic || c.breaks.empty())
      throw InputError(
          "--split-nodes: coordinate " + c.name + " of " + b.input +
          " has no breaks to split (a sliding joint's coordinate has: the beam's element nodes)");
  }
  check_start_in_grid(spec);
  return spec;
}

void build_mechanism(MPI_Comm world, const MechanismBuild& b) {
  // 1. The input, each coordinate's axis and the path the groups walk (build_grid.cpp).
  MechanismBuilder build(world, b);
  // 2. The mode set, checked against the database's limit, and the plan (build_modes.cpp).
  build.choose_mode_set();
  build.print_plan();
  // 3. Groups of ranks_per_point ranks, the checkpoint, the solver (build_points.cpp).
  build.form_groups();
  // 4. The threshold rule's eigenmode count, and a fixed basis's modes (build_modes.cpp).
  build.apply_threshold_rule();
  build.compute_fixed_basis();
  // 5. A tensor grid refined per axis (build_refine.cpp).
  build.refine_tensor_grid();
  // 6. Every point of the path, each group its block (build_points.cpp).
  build.compute_path();
  // 7. The modes tracked along the path (build_tracking.cpp); then a tensor grid's rows and its
  //    invariant axes, or one coordinate's refinement (build_refine.cpp) and its neighbours.
  build.track_path();
  if (build.several_coordinates())
    build.finish_tensor_grid();
  else
    build.refine_and_check_neighbours();
  build.warn_if_modes_change();
  // 8. Written collectively and renamed into place, then the report (build_write.cpp).
  build.write_database();
  build.report();
}

}  // namespace gmp
