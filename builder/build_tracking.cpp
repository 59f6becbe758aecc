// Step 7 of gmp-build (build_steps.hpp): the modes tracked along the grid. The sign of each mode
// follows its neighbour (Ψ_kᵀ M Ψ_{k−1} > 0), within a block directly and across blocks by a
// product scan; one coordinate's points are then checked against their grid neighbours (the MAC,
// and a periodic grid's seam), a tensor grid's records put in row order and its invariant axes
// checked.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "builder/build_steps.hpp"
#include "builder/build_tables.hpp"
#include "builder/collective.hpp"
#include "builder/refinement.hpp"
#include "common/error.hpp"

namespace gmp {

using build::compare;

// 3. Tracking: signs within the block, then across blocks by a product scan (each rank gets
//    the last Ψ of the same place in the previous group).
void MechanismBuilder::track_path() {
  for (size_t r = 1; r < recs_.size(); ++r) {
    Eigen::VectorXd sign, mac;
    compare(M_, recs_[r - 1].psi, recs_[r].psi, &sign, &mac);
    flip_modes(recs_[r], sign);
    if (S_ > 1)
      recs_[r].mac = mac;  // along the path (one coordinate: against the grid neighbour, step 5)
  }
  {
    Eigen::VectorXd relative = Eigen::VectorXd::Ones(nd_), correction(nd_);
    Eigen::MatrixXd prev(n_, nd_);
    std::vector<MPI_Request> req;
    const bool has = !recs_.empty();
    // The neighbour across a block boundary is the group owning the next (previous) point; with
    // more groups than points some blocks are empty and are skipped.
    auto owner = [&](int point) {
      int h = 0;
      while (block(N_, h + 1) <= point) ++h;
      return h;
    };
    if (has && p1_ < N_) {
      req.emplace_back();
      MPI_Isend(recs_.back().psi.data(), n_ * nd_, MPI_DOUBLE, owner(p1_) * K_ + grank_, 7, world_,
                &req.back());
    }
    if (has && p0_ > 0) {
      req.emplace_back();
      MPI_Irecv(prev.data(), n_ * nd_, MPI_DOUBLE, owner(p0_ - 1) * K_ + grank_, 7, world_,
                &req.back());
    }
    MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
    if (has && p0_ > 0) {
      Eigen::VectorXd mac;
      compare(M_, prev, recs_.front().psi, &relative, &mac);
      if (S_ > 1) recs_.front().mac = mac;
    }
    MPI_Scan(relative.data(), correction.data(), nd_, MPI_DOUBLE, MPI_PROD, column_);
    for (MechanismRecord& r : recs_) flip_modes(r, correction);
  }
}

// 4'. A tensor grid: the rows of the block's records, in increasing order for the writer; the
//     worst MAC along the path; and the invariant coordinates' check.
void MechanismBuilder::finish_tensor_grid() {
  N_all_ = N_;
  for (size_t r = 0; r < recs_.size(); ++r) rows_.push_back(path_row_[p0_ + r]);
  std::vector<size_t> order(recs_.size());
  for (size_t r = 0; r < order.size(); ++r) order[r] = r;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t c) { return rows_[a] < rows_[c]; });
  std::vector<MechanismRecord> sorted;
  std::vector<int> sorted_rows;
  for (size_t r : order) sorted.push_back(std::move(recs_[r])), sorted_rows.push_back(rows_[r]);
  recs_ = std::move(sorted);
  rows_ = std::move(sorted_rows);
  for (const MechanismRecord& r : recs_) worst_mac_ = std::min(worst_mac_, r.mac.minCoeff());
  std::vector<int> extent(S_);
  for (int i = 0; i < S_; ++i) extent[i] = static_cast<int>(axes_[i].size());
  try {
    build::check_invariant_axes(world_, grank_ == 0, red_, nd_, extent, rows_, recs_, spec_.path,
                                rank_ == 0);
  } catch (const std::exception& e) {
    err_ = e.what();
  }
  if (any_failed(world_, err_)) throw Error("");
}

// Every rank keeps the sorted grid, the group owning each point and what refinement compares
// there (the records' tables, flattened), gathered from the groups' leaders.
void MechanismBuilder::gather_one(size_t from) {
  const int n_out = static_cast<int>(model_.output_info().size());
  const int n_load = static_cast<int>(load_info_.size());
  std::vector<double> mine;
  if (grank_ == 0)
    for (size_t r = from; r < recs_.size(); ++r) {
      const std::vector<double> f = build::flatten(recs_[r]);
      mine.push_back(recs_[r].theta);
      mine.push_back(g_);
      mine.insert(mine.end(), f.begin(), f.end());
    }
  std::vector<double> got = build::all_gather(world_, mine);
  const size_t per = 2 + build::flat_size(nd_, n_out, n_load, 1);
  for (size_t at = 0; at < got.size(); at += per) {
    const size_t pos = std::lower_bound(all_.begin(), all_.end(), got[at]) - all_.begin();
    all_.insert(all_.begin() + pos, got[at]);
    owner_of_.insert(owner_of_.begin() + pos, static_cast<int>(got[at + 1]));
    summary_.insert(summary_.begin() + pos,
                    std::vector<double>(got.begin() + at + 2, got.begin() + at + per));
  }
}

// The Ψ of the points want[k] (by θ, held by group src[k]) sent to every rank of group dst[k]
// (from the rank of equal place); on each rank, its requests' Ψ by k. Tags repeat past the
// 32767 that MPI guarantees, which is safe: messages between two ranks with one tag arrive in
// the order sent, and both sides go through the requests in the same order.
std::map<int, Eigen::MatrixXd> MechanismBuilder::exchange(const std::vector<double>& want,
                                                          const std::vector<int>& src,
                                                          const std::vector<int>& dst) {
  std::map<int, Eigen::MatrixXd> got;
  std::vector<MPI_Request> req;
  for (size_t k = 0; k < want.size(); ++k) {
    const int from = src[k] * K_ + grank_, to = dst[k] * K_ + grank_;
    if (g_ == src[k]) {
      const auto it = std::find_if(recs_.begin(), recs_.end(),
                                   [&](const MechanismRecord& r) { return r.theta == want[k]; });
      if (it == recs_.end())
        throw Error("internal: point " + std::to_string(want[k]) + " is not held by its owner");
      if (to == rank_) {
        got[static_cast<int>(k)] = it->psi;
      } else {
        req.emplace_back();
        MPI_Isend(it->psi.data(), n_ * nd_, MPI_DOUBLE, to, static_cast<int>(k % 32767), world_,
                  &req.back());
      }
    }
    if (g_ == dst[k] && from != rank_) {
      Eigen::MatrixXd& m = got[static_cast<int>(k)];
      m.resize(n_, nd_);
      req.emplace_back();
      MPI_Irecv(m.data(), n_ * nd_, MPI_DOUBLE, from, static_cast<int>(k % 32767), world_,
                &req.back());
    }
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
  return got;
}

void MechanismBuilder::refine_and_check_neighbours() {
  gather_one(0);
  refine_one_coordinate();
  N_all_ = static_cast<int>(all_.size());
  check_neighbours_one_coordinate();
}

// 5. Every point against the one before it (the last across the seam of a periodic grid): the
//    MAC, and a periodic grid must close with every sign positive.
void MechanismBuilder::check_neighbours_one_coordinate() {
  rows_ = rows_in_grid(all_, recs_);
  std::vector<double> want;
  std::vector<int> src, dst, row_of;
  for (int row = 0; row < N_all_; ++row) {
    const int before = row > 0 ? row - 1 : (red_.periodic && N_all_ > 1 ? N_all_ - 1 : -1);
    if (before < 0) continue;
    want.push_back(all_[before]);
    src.push_back(owner_of_[before]);
    dst.push_back(owner_of_[row]);
    row_of.push_back(row);
  }
  std::string what;
  try {
    const std::map<int, Eigen::MatrixXd> prev = exchange(want, src, dst);
    for (const auto& [k, psi] : prev) {
      const int row = row_of[k];
      const size_t r = std::lower_bound(rows_.begin(), rows_.end(), row) - rows_.begin();
      Eigen::VectorXd sign, mac;
      compare(M_, psi, recs_[r].psi, &sign, &mac);
      worst_mac_ = std::min(worst_mac_, mac.minCoeff());
      if (row > 0) {
        recs_[r].mac = mac;
      } else {  // the seam
        recs_[r].mac = Eigen::VectorXd::Ones(nd_);
        for (int j = 0; j < nd_; ++j)
          if (sign(j) < 0) what += " " + std::to_string(j + 1);
      }
    }
    for (size_t r = 0; r < recs_.size(); ++r)
      if (rows_[r] == 0 && !red_.periodic) recs_[r].mac = Eigen::VectorXd::Ones(nd_);
  } catch (const std::exception& e) {
    err_ = e.what();
  }
  if (!what.empty() && grank_ == 0)
    err_ = "the tracked mode(s)" + what +
           " come back with the opposite sign after one period: a mode crossing inside the "
           "period?";
  sync_failure();
}

void MechanismBuilder::warn_if_modes_change() {
  MPI_Allreduce(&worst_mac_, &worst_all_, 1, MPI_DOUBLE, MPI_MIN, world_);
  if (rank_ == 0 && worst_all_ < 0.5)
    std::fprintf(
        stderr,
        "  warning: a mode changes between neighbouring points (MAC %.3f): modes cross or veer; "
        "refine the grid or keep another number of modes\n",
        worst_all_);
}

}  // namespace gmp
