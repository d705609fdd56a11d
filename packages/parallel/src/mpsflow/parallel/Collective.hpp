#pragma once
/// \file Collective.hpp
/// \brief The reductions a distributed step needs (max, min, sum of one value over the ranks) and the
/// agreement on an error: a failure found on one rank (a particle through a wall) must stop every rank at
/// the same step with the same message, never leave the others waiting in a collective call.
#include <mpi.h>

#include <string>
#include <type_traits>
#include <vector>

namespace mpsflow {

/// v reduced by op over the ranks, on every rank (double, long long or int).
template <class T>
T all_reduce(MPI_Comm comm, T v, MPI_Op op) {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, long long> || std::is_same_v<T, int>);
  const MPI_Datatype type =
      std::is_same_v<T, double> ? MPI_DOUBLE : (std::is_same_v<T, long long> ? MPI_LONG_LONG : MPI_INT);
  T out = v;
  MPI_Allreduce(&v, &out, 1, type, op, comm);
  return out;
}
template <class T>
T global_max(MPI_Comm comm, T v) { return all_reduce(comm, v, MPI_MAX); }
template <class T>
T global_min(MPI_Comm comm, T v) { return all_reduce(comm, v, MPI_MIN); }
template <class T>
T global_sum(MPI_Comm comm, T v) { return all_reduce(comm, v, MPI_SUM); }

/// Every rank's value, in rank order (on every rank).
inline std::vector<double> all_gather(MPI_Comm comm, double v) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  std::vector<double> out(size);
  MPI_Allgather(&v, 1, MPI_DOUBLE, out.data(), 1, MPI_DOUBLE, comm);
  return out;
}

/// Every rank's doubles, concatenated in rank order (on every rank).
inline std::vector<double> all_gather(MPI_Comm comm, const std::vector<double>& local) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  const int n = int(local.size());
  std::vector<int> counts(size), starts(size + 1, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 0; r < size; ++r) starts[r + 1] = starts[r] + counts[r];
  std::vector<double> out(starts[size]);
  MPI_Allgatherv(local.data(), n, MPI_DOUBLE, out.data(), counts.data(), starts.data(), MPI_DOUBLE, comm);
  return out;
}

/// The message of the lowest rank whose `local` is not empty, on every rank ("" when no rank has one).
/// Collective: call it at the same point on every rank.
inline std::string first_error(MPI_Comm comm, const std::string& local) {
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  const int mine = local.empty() ? size : rank;
  int first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return "";
  int len = rank == first ? int(local.size()) : 0;
  MPI_Bcast(&len, 1, MPI_INT, first, comm);
  std::string msg(size_t(len), ' ');
  if (rank == first) msg = local;
  MPI_Bcast(msg.data(), len, MPI_CHAR, first, comm);
  if (size > 1) msg += " (on rank " + std::to_string(first) + ")";
  return msg;
}

}  // namespace mpsflow
