#pragma once
/// \file ParticleDatasets.hpp
/// \brief The owned particles of a set as HDF5 datasets, the one layout snapshots and checkpoints share.
#include <vector>

#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/io/Hdf5.hpp"

namespace mpsflow {

/// position, velocity (`vector_cols` columns: D for a checkpoint; 3 for a snapshot, which XDMF reads as XYZ,
/// zero beyond D), pressure, number_density, kind, id of the owned particles, in their order.
template <int D>
std::vector<io::Dataset> owned_particle_datasets(const ParticleSet<D>& ps, size_t vector_cols) {
  const size_t n = ps.num_owned;
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
  auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
  auto hn = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.n);
  auto hk = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
  auto hid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  io::Dataset pos{"position", n, vector_cols}, vel{"velocity", n, vector_cols}, pr{"pressure", n},
      nd{"number_density", n}, kind{"kind", n}, id{"id", n};
  pos.doubles.assign(vector_cols * n, 0.0);
  vel.doubles.assign(vector_cols * n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) {
      pos.doubles[vector_cols * i + k] = hx(i, k);
      vel.doubles[vector_cols * i + k] = hu(i, k);
    }
    pr.doubles.push_back(hp(i));
    nd.doubles.push_back(hn(i));
    kind.ints.push_back(hk(i));
    id.ints.push_back(hid(i));
  }
  return {pos, vel, pr, nd, kind, id};
}

}  // namespace mpsflow
