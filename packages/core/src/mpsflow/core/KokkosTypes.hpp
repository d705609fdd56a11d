#pragma once
/// \file KokkosTypes.hpp
/// \brief Kokkos spaces, policies and view aliases used by every mpsflow kernel.
///
/// The particle device is taken from the Tpetra node so particle views and the PPE matrix live in the
/// same memory space.
#include <Kokkos_Core.hpp>
#include <string>
#include <Tpetra_Details_DefaultTypes.hpp>

namespace mpsflow {

using Node = Tpetra::Details::DefaultTypes::node_type;
using Device = Node::device_type;
using ExecSpace = Device::execution_space;
using MemSpace = Device::memory_space;

template <class T>
using View = Kokkos::View<T, Device>;
using RangePolicy = Kokkos::RangePolicy<ExecSpace>;
/// For pair loops whose cost per particle varies widely (fluid against idle solids with empty lists, which
/// the cell order puts in long runs): threads take chunks as they finish, not one fixed block each. Only for
/// parallel_for, where every index writes its own result: reductions keep the static RangePolicy so that
/// their sums are the same run after run.
using BalancedPolicy = Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>;

/// A view of n entries without the zero-fill, for work arrays whose every entry the next kernel writes (a fill
/// is a full pass over memory, and the step allocates tens of MB a step: doc/performance.md).
template <class T>
View<T> uninitialized_view(const std::string& label, size_t n) {
  return View<T>(Kokkos::view_alloc(Kokkos::WithoutInitializing, label), n);
}

/// Index of a particle in the local particle set.
using Index = int;

}  // namespace mpsflow
