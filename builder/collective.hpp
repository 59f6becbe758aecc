// Collective error reporting of the builder: every rank's failure reaches rank 0's stderr.
#pragma once

#include <mpi.h>

#include <cstdio>
#include <string>
#include <vector>

namespace gmp {

/// Prints the messages of every failing rank on rank 0; true if any rank failed.
inline bool any_failed(MPI_Comm comm, const std::string& my_error) {
  int mine = my_error.empty() ? 0 : 1, any = 0;
  MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, comm);
  if (!any) return false;
  int rank, size;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int len = static_cast<int>(my_error.size());
  std::vector<int> lens(size), offs(size, 0);
  MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, comm);
  int total = 0;
  for (int r = 0; r < size; ++r) {
    offs[r] = total;
    total += lens[r];
  }
  std::string all(rank == 0 ? total : 0, '\0');
  MPI_Gatherv(my_error.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, 0,
              comm);
  if (rank == 0)
    for (int r = 0; r < size; ++r)
      if (lens[r])
        std::fprintf(stderr, "gmp-build: error on rank %d: %s\n", r,
                     all.substr(offs[r], lens[r]).c_str());
  return true;
}

}  // namespace gmp
