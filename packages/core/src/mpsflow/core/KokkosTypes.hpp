#pragma once
/// \file KokkosTypes.hpp
/// \brief Kokkos spaces, policies and view aliases used by every mpsflow kernel.
///
/// The particle device is taken from the Tpetra node so particle views and the PPE matrix live in the
/// same memory space.
#include <Kokkos_Core.hpp>
#include <string>
#include <utility>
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

/// A work array kept from one step to the next. `get(n)` returns exactly n entries (rows, for a rank-2 type
/// such as double*[3]) at the front of a buffer that is reallocated, without its zero-fill and with 25 %
/// headroom, only when n exceeds it: a step of about the last step's size allocates nothing, and touches no
/// fresh page (first-touch page faults do not scale with threads: doc/performance.md). The entries hold what
/// the last user left; `filled(n, v)` sets them first. A view from `get` is valid until the next `get` of the
/// same Scratch: give each use in a step its own.
template <class DataType>
class Scratch {
 public:
  using view_type = View<DataType>;
  explicit Scratch(std::string label) : label_(std::move(label)) {}

  view_type get(size_t n) {
    if (buffer_.extent(0) < n) {
      buffer_ = view_type();  // free the old one before the new one is touched
      buffer_ = view_type(Kokkos::view_alloc(Kokkos::WithoutInitializing, label_), n + n / 4 + 16);
    }
    if constexpr (view_type::rank == 1)
      return Kokkos::subview(buffer_, std::make_pair(size_t(0), n));
    else
      return Kokkos::subview(buffer_, std::make_pair(size_t(0), n), Kokkos::ALL);
  }
  /// The buffer's first entry (what every view from `get` starts at), null before the first `get`.
  const void* data() const { return buffer_.data(); }

  template <class V>
  view_type filled(size_t n, const V& value) {
    view_type v = get(n);
    Kokkos::deep_copy(v, value);
    return v;
  }

 private:
  std::string label_;
  view_type buffer_;
};

/// Index of a particle in the local particle set.
using Index = int;

}  // namespace mpsflow
