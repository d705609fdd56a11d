#pragma once
/// \file Scheme.hpp
/// \brief Run-time choice of the MPS operators (gradient, Laplacian, source, free surface, viscosity).
#include <Teuchos_ParameterList.hpp>
#include <Teuchos_RCP.hpp>
#include <string>

namespace mpsflow {

enum class GradientModel { Standard, CMPS, CMPSLocalMin, Difference };
enum class LaplacianModel { Standard, HL };
enum class SourceModel { Standard, HS };

/// The scheme of a run, read from the "Scheme" sublist. Radii are absolute (re/d0 times d0).
struct Scheme {
  GradientModel gradient = GradientModel::CMPS;
  LaplacianModel laplacian = LaplacianModel::HL;
  SourceModel source = SourceModel::HS;
  bool cmps_surface_reference = true;  ///< CMPS reference C = 0 (the free-surface value) or the lowest fluid p
  bool cmps_clip_negative = true;      ///< CMPS takes negative pressures as 0 (no attracting pairs)
  double cmps_offset_scale = 1.0;  ///< s of the CMPS term s 2 (p_i - C): 1 = CMPS (a diagnostic otherwise)
  bool cmps_offset_in_ppe = false;  ///< the PPE matrix also holds the divergence of CMPS's term 2 p_i G_i
  /// the PPE matrix also holds the divergence of the standard gradient's term (p_i - pmin_i) G_i on the rows
  /// beside the free surface, where pmin_i = 0 makes it p_i G_i (doc/theory.md)
  bool standard_offset_in_ppe = false;
  bool gradient_wendland = false;  ///< the gradient's pair weight: Wendland-derived (true) or re/r - 1 (false)
  bool gradient_correction = false;     ///< GC: the gradient's pair sum times the inverse moment matrix C_i
  double gc_max_condition = 20.0;       ///< GC falls back to the uncorrected sum where cond(C_i^-1) exceeds this
  bool gc_surface_only = false;         ///< GC on free-surface particles (n* < beta n0) only
  double beta = 0.97;            ///< free surface: n* < beta n0
  /// free surface also where the neighbour count (all kinds, within re of n) is below this times the lattice's
  /// (0: off); catches a droplet pressed against a wall, whose n* the close pairs raise above beta n0
  double neighbor_beta = 0.0;
  /// Dirichlet value of a free-surface particle: 0 at its centre (the paper), or the pressure half a spacing
  /// below the surface, by the body force (hydrostatic: rho (d0/2) max(0, -g . n), n the outward normal) or by
  /// the last step's corrected pressure gradient (gradient: (d0/2) max(0, -n . G)); doc/theory.md
  bool surface_pressure_hydrostatic = false;
  bool surface_pressure_gradient = false;
  bool walls_in_ppe = false;  ///< wall particles are PPE unknowns (theory.md) or take extrapolated pressure
  bool solid_pressure_floor = false;  ///< extrapolated solid pressures below 0 (the free surface's) are taken as 0
  bool pmin_fluid_only = false;       ///< standard gradient: pmin_i over fluid neighbours only
  bool ecs = false;                 ///< error-compensating source of Khayyer & Gotoh 2011 (with HS)
  double density_relaxation = 0.0;  ///< gamma of the added density-error term gamma (rho/dt^2)(n*-n0)/n0
  double re_number_density = 0;  ///< kernel radii [m]
  double re_gradient = 0;
  double re_laplacian = 0;
  double re_source = 0;
  bool collision = false;                 ///< Koshizuka's collisions between fluid particles
  double collision_distance = 0.0;        ///< fluid pairs [m]
  double collision_restitution = 0.2;
  bool wall_contact = true;               ///< fluid against solids, approaching: no penetration (every scheme)
  double wall_contact_distance = 0.0;     ///< fluid-solid pairs [m]
  double wall_contact_restitution = 0.2;
  bool stabilization = false;            ///< DS: pairs closer than stabilization_distance are pushed back to it
  double stabilization_distance = 0.0;   ///< d_DS [m]
  bool shifting = false;           ///< particle shifting after the correction (and collisions, DS)
  double shifting_coefficient = 1.0;  ///< A of dr = -A re |u| dt gradC
  double shifting_max = 0.0;       ///< cap of one shift [m]
  bool viscosity = false;
  double nu = 0.0;  ///< kinematic viscosity [m^2/s]

  double max_radius() const;
  std::string name() const;  ///< e.g. "CMPS-HS-HL"

  static Teuchos::RCP<const Teuchos::ParameterList> getValidParameters();
  /// Entries that are valid alone but do nothing together (ECS without the HS source, a GC scope without GC)
  /// throw std::invalid_argument naming both entries and what is valid.
  static void check_combinations(const Teuchos::ParameterList& validated);
  /// Validates (setting defaults in place) and reads the sublist. d0 converts re/d0 into metres.
  static Scheme from_parameters(Teuchos::ParameterList& list, double d0);
};

}  // namespace mpsflow
