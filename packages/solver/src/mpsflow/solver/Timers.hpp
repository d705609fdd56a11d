#pragma once
/// \file Timers.hpp
/// \brief Wall time per component of the step, per step and accumulated over the run.
#include <Kokkos_Core.hpp>
#include <Kokkos_Timer.hpp>
#include <impl/Kokkos_Profiling_Interface.hpp>
#include <array>
#include <string>

namespace mpsflow {

/// Assembly is our CSR fill (and, on several ranks, the global row numbering); Pinning the isolated-cluster
/// search before it; Matrix Tpetra's construction of the CrsMatrix, its maps and import from our CSR.
enum class Component : int { Neighbor = 0, Operators, Assembly, Preconditioner, Solve, Output, Pinning, Matrix, Count };
inline const char* component_name(Component c) {
  static const char* names[] = {"neighbor", "operators", "assembly", "preconditioner", "solve", "output", "pinning",
                                "matrix"};
  return names[int(c)];
}

class Timers {
 public:
  static constexpr int N = int(Component::Count);
  /// Adds the seconds since the last mark to component c (fencing first so device work is counted).
  void charge(Component c) {
    Kokkos::fence();
    const double s = clock_.seconds();
    step_[int(c)] += s;
    total_[int(c)] += s;
    clock_.reset();
  }
  void add(Component c, double s) { step_[int(c)] += s; total_[int(c)] += s; }
  void mark() { Kokkos::fence(); clock_.reset(); }
  void new_step() { step_.fill(0.0); }
  double step(Component c) const { return step_[int(c)]; }
  double total(Component c) const { return total_[int(c)]; }
  const std::array<double, N>& totals() const { return total_; }
  /// A restarted run's totals continue from its checkpoint's.
  void restore_totals(const std::array<double, N>& t) { total_ = t; }

 private:
  Kokkos::Timer clock_;
  std::array<double, N> step_{}, total_{};
};

/// Kokkos profiling regions for the phases of a step, one after the other: enter() closes the open phase and
/// opens the next, the destructor closes the last. Kokkos Tools (e.g. the space-time stack) then profile a
/// run without code changes (doc/performance.md, "Profiling"); without a tool loaded they cost a branch.
class PhaseRegions {
 public:
  PhaseRegions() = default;
  explicit PhaseRegions(const char* first) { enter(first); }
  PhaseRegions(const PhaseRegions&) = delete;
  PhaseRegions& operator=(const PhaseRegions&) = delete;
  ~PhaseRegions() { leave(); }
  void enter(const char* name) {
    leave();
    Kokkos::Profiling::pushRegion(name);
    open_ = true;
  }
  void leave() {
    if (open_) Kokkos::Profiling::popRegion();
    open_ = false;
  }

 private:
  bool open_ = false;
};

}  // namespace mpsflow
