// Step 8 of gmp-build (build_steps.hpp): the database written collectively under a temporary name
// and renamed into place (the checkpoint removed), then the report.
#include <sys/resource.h>
#include <unistd.h>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "builder/build_steps.hpp"
#include "builder/build_tables.hpp"
#include "builder/collective.hpp"
#include "builder/database_writer.hpp"
#include "common/error.hpp"

namespace gmp {

void MechanismBuilder::write_database() {
  MechanismHeader h;
  h.base.input_text = spec_.text;
  h.base.mode_set = mode_set_;
  h.base.n_dof = n_;
  h.base.n_modes = nd_;
  h.base.n_freq = nev_;
  h.base.n_points = N_all_;
  h.base.ranks = size_;
  h.base.ranks_per_point = K_;
  h.base.write_psi = b_.write_psi;
  h.base.build_seconds = MPI_Wtime() - t_start_;
  h.outputs = model_.output_info();
  h.base.n_out = static_cast<int>(h.outputs.size());
  for (int i = 0; i < S_; ++i) {
    CoordinateHeader c;
    c.name = coords_[i].name;
    for (const OutputInfo& o : h.outputs)
      if (o.depends == OutputInfo::Depends::coordinate && o.coordinate == i) c.units = o.units;
    const AxisSpec& x = red_.axes.at(i);
    if (c.units.empty()) c.units = x.periodic || x.invariant ? "rad" : "1";
    c.imposed = coords_[i].imposed;
    c.periodic = x.periodic;
    c.invariant = x.invariant;
    c.period = x.periodic ? 2 * M_PI : 0.0;
    c.range_min = S_ == 1 ? red_.range[0] : axes_[i].front();
    c.range_max = S_ == 1 ? red_.range[1] : (x.periodic ? x.range[1] : axes_[i].back());
    c.law = model_.coordinate(i);
    c.values = axes_[i];
    h.coordinates.push_back(c);
  }
  h.stress_stiffening = mo_.stress_stiffening && !mo_.prestress_modal;
  h.modal_prestress = mo_.prestress_modal;
  h.loads = model_.load_info();
  h.mode_kinds = build::mode_kinds(mo_, red_, coords_);
  h.second_order_outputs = mo_.second_order_outputs;
  h.load_stiffening = mo_.load_stiffening;
  h.step = spec_.integrator.step;
  h.rho_inf = spec_.integrator.rho_inf;
  h.scenario = model_.scenario();
  long pid = rank_ == 0 ? static_cast<long>(getpid()) : 0;
  MPI_Bcast(&pid, 1, MPI_LONG, 0, world_);
  const std::string tmp = b_.output + ".tmp." + std::to_string(pid);
  const double tw = MPI_Wtime();
  try {
    write_mechanism_database(world_, tmp, h, rows_, recs_, grank_ == 0);
  } catch (const std::exception& e) {
    err_ = e.what();
  }
  times_.write = MPI_Wtime() - tw;
  bool failed = any_failed(world_, err_);
  if (!failed && rank_ == 0 && std::rename(tmp.c_str(), b_.output.c_str()) != 0)
    err_ = "renaming " + tmp + " to " + b_.output + " failed";
  failed = failed || any_failed(world_, err_);
  if (failed && rank_ == 0) std::remove(tmp.c_str());
  if (!failed && rank_ == 0) Checkpoint::remove(b_.output);  // the database is in place
  if (failed) throw Error("");
}

void MechanismBuilder::report() const {
  double mine[5] = {times_.assembly, times_.eigensolve, times_.static_modes,
                    times_.selection + times_.projection, times_.write},
         worst[5];
  MPI_Reduce(mine, worst, 5, MPI_DOUBLE, MPI_MAX, 0, world_);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  long peak_kb = ru.ru_maxrss, peak_all = 0;  // Linux: kilobytes
  MPI_Reduce(&peak_kb, &peak_all, 1, MPI_LONG, MPI_MAX, 0, world_);
  if (rank_ == 0)
    std::fprintf(
        stderr,
        "gmp-build: wrote %s (%d points, %d modes: %s)\n  stages (slowest rank) [s]: assembly "
        "%.3f, "
        "eigensolve %.3f, static modes %.3f, sensitivity and projection %.3f, write %.3f\n"
        "  wall time %.3f s; min MAC with the neighbour %.6f; peak memory per rank %.1f MB\n",
        b_.output.c_str(), N_all_, nd_, mode_set_.c_str(), worst[0], worst[1], worst[2], worst[3],
        worst[4], MPI_Wtime() - t_start_, worst_all_, peak_all / 1024.0);
}

}  // namespace gmp
