#pragma once
/// \file ParticleExchange.hpp
/// \brief The one home of inter-rank particle transport: plain MPI (Alltoall for counts, Alltoallv for the
/// payload), wrapped so that every other component moves particles through `send` and `refresh` only.
///
/// A send list is a set of (local particle, destination rank) pairs. Received particles arrive grouped by
/// source rank in increasing rank order, each group in the order its sender listed them, so a list that
/// is sent again (`refresh`) lands in the same slots: ghosts are refreshed in place.
#include <mpi.h>

#include <Teuchos_Comm.hpp>
#include <Teuchos_DefaultMpiComm.hpp>
#include <Teuchos_RCP.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mpsflow/core/ParticleSet.hpp"

namespace mpsflow {

/// The raw MPI communicator behind a Teuchos communicator (MPI_COMM_SELF for a serial one).
inline MPI_Comm raw_mpi_comm(const Teuchos::RCP<const Teuchos::Comm<int>>& comm) {
  const auto mpi = Teuchos::rcp_dynamic_cast<const Teuchos::MpiComm<int>>(comm);
  if (mpi.is_null()) return MPI_COMM_SELF;
  return (*mpi->getRawMpiComm())();
}

/// Who sends which local particles to whom, and how many arrive from each rank. Built once by `plan`,
/// reused by every `send`/`refresh` with the same lists.
struct ExchangePlan {
  std::vector<int> send_index;  ///< local particle indices, grouped by destination rank
  std::vector<int> send_count;  ///< per destination rank
  std::vector<int> recv_count;  ///< per source rank
  int total_received() const {
    int s = 0;
    for (int c : recv_count) s += c;
    return s;
  }
};

class ParticleExchange {
 public:
  explicit ParticleExchange(Teuchos::RCP<const Teuchos::Comm<int>> comm)
      : comm_(std::move(comm)), raw_(raw_mpi_comm(comm_)), size_(comm_->getSize()) {}

  int size() const { return size_; }
  int rank() const { return comm_->getRank(); }
  const Teuchos::RCP<const Teuchos::Comm<int>>& comm() const { return comm_; }

  /// A plan from (local index, destination) pairs; the counts are exchanged here (collective).
  ExchangePlan plan(const std::vector<std::pair<int, int>>& index_rank) const {
    ExchangePlan pl;
    pl.send_count.assign(size_, 0);
    for (const auto& ir : index_rank) {
      if (ir.second < 0 || ir.second >= size_) throw std::logic_error("ParticleExchange: destination out of range");
      ++pl.send_count[ir.second];
    }
    std::vector<int> start(size_ + 1, 0);
    for (int r = 0; r < size_; ++r) start[r + 1] = start[r] + pl.send_count[r];
    pl.send_index.resize(index_rank.size());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (const auto& ir : index_rank) pl.send_index[fill[ir.second]++] = ir.first;
    pl.recv_count.assign(size_, 0);
    MPI_Alltoall(pl.send_count.data(), 1, MPI_INT, pl.recv_count.data(), 1, MPI_INT, raw_);
    return pl;
  }

  /// Every field of the listed particles, packed as doubles (positions, velocities, pressure, number
  /// density) and integers (kind, id). Returns the received particles in a set of their own: in `into`'s
  /// buffers where given (valid until its next use), else in new views.
  template <int D>
  ParticleSet<D> send(const ParticleSet<D>& ps, const ExchangePlan& pl, ParticleStore<D>* into = nullptr) const {
    constexpr int nd = 2 * D + 2;
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
    auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
    auto n = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.n);
    auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
    const int ns = int(pl.send_index.size());
    std::vector<double> dbuf(size_t(ns) * nd);
    std::vector<long long> ibuf(size_t(ns) * 2);
    for (int s = 0; s < ns; ++s) {
      const int i = pl.send_index[s];
      double* d = &dbuf[size_t(s) * nd];
      for (int k = 0; k < D; ++k) {
        d[k] = x(i, k);
        d[D + k] = u(i, k);
      }
      d[2 * D] = p(i);
      d[2 * D + 1] = n(i);
      ibuf[2 * size_t(s)] = kind(i);
      ibuf[2 * size_t(s) + 1] = id(i);
    }
    const int nr = pl.total_received();
    std::vector<double> drecv(size_t(nr) * nd);
    std::vector<long long> irecv(size_t(nr) * 2);
    alltoallv(dbuf.data(), drecv.data(), pl, nd, MPI_DOUBLE);
    alltoallv(ibuf.data(), irecv.data(), pl, 2, MPI_LONG_LONG);
    ParticleSet<D> out = into ? into->get(nr) : ParticleSet<D>(nr);
    auto ox = Kokkos::create_mirror_view(out.x);
    auto ou = Kokkos::create_mirror_view(out.u);
    auto op = Kokkos::create_mirror_view(out.p);
    auto on = Kokkos::create_mirror_view(out.n);
    auto okind = Kokkos::create_mirror_view(out.kind);
    auto oid = Kokkos::create_mirror_view(out.id);
    for (int s = 0; s < nr; ++s) {
      const double* d = &drecv[size_t(s) * nd];
      for (int k = 0; k < D; ++k) {
        ox(s, k) = d[k];
        ou(s, k) = d[D + k];
      }
      op(s) = d[2 * D];
      on(s) = d[2 * D + 1];
      okind(s) = int(irecv[2 * size_t(s)]);
      oid(s) = irecv[2 * size_t(s) + 1];
    }
    Kokkos::deep_copy(out.x, ox);
    Kokkos::deep_copy(out.u, ou);
    Kokkos::deep_copy(out.p, op);
    Kokkos::deep_copy(out.n, on);
    Kokkos::deep_copy(out.kind, okind);
    Kokkos::deep_copy(out.id, oid);
    return out;
  }

  /// One scalar field of the listed particles into `dest` starting at slot `first` (ghost refresh:
  /// the slots the same plan filled when it was first sent).
  void refresh(const View<double*>& field, const ExchangePlan& pl, Index first) const {
    auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), field);
    std::vector<double> buf(pl.send_index.size());
    for (size_t s = 0; s < buf.size(); ++s) buf[s] = f(pl.send_index[s]);
    std::vector<double> recv(pl.total_received());
    alltoallv(buf.data(), recv.data(), pl, 1, MPI_DOUBLE);
    for (size_t s = 0; s < recv.size(); ++s) f(first + Index(s)) = recv[s];
    Kokkos::deep_copy(field, f);
  }

  /// A vector field (positions, velocities) likewise.
  template <int D>
  void refresh(const View<double* [D]>& field, const ExchangePlan& pl, Index first) const {
    auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), field);
    std::vector<double> buf(pl.send_index.size() * D);
    for (size_t s = 0; s < pl.send_index.size(); ++s)
      for (int k = 0; k < D; ++k) buf[s * D + k] = f(pl.send_index[s], k);
    std::vector<double> recv(size_t(pl.total_received()) * D);
    alltoallv(buf.data(), recv.data(), pl, D, MPI_DOUBLE);
    for (size_t s = 0; s < recv.size() / D; ++s)
      for (int k = 0; k < D; ++k) f(first + Index(s), k) = recv[s * D + k];
    Kokkos::deep_copy(field, f);
  }

 private:
  void alltoallv(const void* send, void* recv, const ExchangePlan& pl, int per_item, MPI_Datatype type) const {
    std::vector<int> sc(size_), sd(size_), rc(size_), rd(size_);
    int so = 0, ro = 0;
    for (int r = 0; r < size_; ++r) {
      sc[r] = pl.send_count[r] * per_item;
      rc[r] = pl.recv_count[r] * per_item;
      sd[r] = so;
      rd[r] = ro;
      so += sc[r];
      ro += rc[r];
    }
    const int err = MPI_Alltoallv(send, sc.data(), sd.data(), type, recv, rc.data(), rd.data(), type, raw_);
    if (err != MPI_SUCCESS) throw std::runtime_error("ParticleExchange: MPI_Alltoallv failed");
  }

  Teuchos::RCP<const Teuchos::Comm<int>> comm_;
  MPI_Comm raw_;
  int size_;
};

}  // namespace mpsflow
