#include "mpsflow/operators/Scheme.hpp"

#include <Teuchos_StandardParameterEntryValidators.hpp>
#include <algorithm>
#include <stdexcept>

namespace mpsflow {

using Teuchos::ParameterList;
using Teuchos::RCP;
using Teuchos::rcp;

namespace {
RCP<Teuchos::EnhancedNumberValidator<double>> range(double lo, double hi) {
  return rcp(new Teuchos::EnhancedNumberValidator<double>(lo, hi));
}
template <class E, int N>
RCP<Teuchos::StringToIntegralParameterEntryValidator<E>> choices(const Teuchos::Tuple<std::string, N>& names,
                                                                  const Teuchos::Tuple<std::string, N>& docs,
                                                                  const Teuchos::Tuple<E, N>& values,
                                                                  const std::string& name) {
  return rcp(new Teuchos::StringToIntegralParameterEntryValidator<E>(names, docs, values, name));
}
}  // namespace

RCP<const ParameterList> Scheme::getValidParameters() {
  static RCP<ParameterList> valid;
  if (!valid.is_null()) return valid;
  valid = rcp(new ParameterList("Scheme"));
  valid->set("Gradient", "CMPS", "Pressure gradient model",
             choices<GradientModel, 4>(
                 Teuchos::tuple<std::string>("standard", "CMPS", "CMPS-local-min", "difference"),
                 Teuchos::tuple<std::string>(
                     "Koshizuka & Oka 1996: (d/n0) sum (p_j - pmin_i) r/r^2 w",
                     "antisymmetric (conserves momentum): (d/n0) sum ((p_i + p_j) - 2 C) r/r^2 w with one reference C "
                     "for the whole set (CMPS Reference; doc/theory.md: why not the local minima)",
                     "theory.md's literal form (d/n0) sum ((p_i + p_j) - (pmin_i + pmin_j)) r/r^2 w with local minima: "
                     "vanishes for linear fields on a lattice; kept to show it",
                     "(d/n0) sum (p_j - p_i) r/r^2 w: first-order consistent, the form Gradient Correction makes exact "
                     "for linear fields on any positions (no repulsive offset: unstable alone)"),
                 Teuchos::tuple(GradientModel::Standard, GradientModel::CMPS, GradientModel::CMPSLocalMin,
                                GradientModel::Difference),
                 "Gradient"));
  valid->set("Gradient Correction", false,
             "GC (Khayyer & Gotoh 2011): multiply the gradient's pair sum at i by the inverse of the moment matrix "
             "C_i = (d/n0) sum r r^T / r^2 w (the identity on a full lattice), so that the difference form is "
             "exact for linear fields on disordered positions (doc/theory.md)");
  valid->set("Gradient Correction Scope", "all",
             "GC only: all particles, or free-surface particles only (n* < beta n0, the PPE's Dirichlet rule): "
             "there the support is cut and the uncorrected sum carries about half of the gradient; elsewhere the "
             "scheme keeps its own form (CMPS stays antisymmetric in the bulk)",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("all", "surface"))));
  valid->set("Gradient Correction Max Condition", 20.0,
             "GC only: where the moment matrix is ill-conditioned (cond_F(C_i) above this: a particle with few or "
             "one-sided neighbours, a splash) the uncorrected sum is used",
             range(1.0, 1e6));
  valid->set("CMPS Reference", "surface",
             "Gradient = CMPS only: the reference C of the pair scalar (p_i + p_j) - 2 C. surface: C = 0, the "
             "free-surface (Dirichlet) pressure, so the pressure-proportional error 2 (p_i - C) sum r/r^2 w vanishes "
             "on the surface, where the support is cut (doc/theory.md). minimum: C = the lowest fluid pressure of "
             "the step, at most 0 (the earlier form: one strongly negative pressure anywhere pushes every surface "
             "particle outward)",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("surface", "minimum"))));
  valid->set("CMPS Negative Pressure", "clip",
             "Gradient = CMPS with CMPS Reference = surface: clip takes negative pressures as 0 in the pair scalar, "
             "so no pair attracts (a particle method cannot hold tension: attracting pairs clump, the tensile "
             "instability); keep uses them, for a scene whose physics needs tension (the excited tank's troughs)",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("clip", "keep"))));
  valid->set("CMPS Offset Scale", 1.0,
             "Gradient = CMPS only, a diagnostic: the gradient is (d/n0) sum [(p_j - p_i) + s 2 (p_i - C)] r/r^2 w; "
             "s = 1 is CMPS (antisymmetric); any other s breaks antisymmetry and exists to measure what the "
             "pressure-proportional term does to stability (doc/validation.md)",
             range(0.0, 2.0));
  valid->set("CMPS Offset In PPE", false,
             "Gradient = CMPS, CMPS Reference = surface: the PPE matrix also holds what CMPS's pressure-proportional "
             "term 2 p_i (d/n0) sum r/r^2 w does to the HS source (symmetrised), so the correction does not overshoot "
             "where that sum is not 0 (a close pair, a disordered start; doc/theory.md); beyond the paper");
  valid->set("Standard Offset In PPE", false,
             "Gradient = standard, Free Surface Pressure = zero: the PPE matrix also holds what the standard "
             "gradient's pressure-proportional term (p_i - pmin_i) (d/n0) sum r/r^2 w does to the HS source, on "
             "the rows with a free-surface (Dirichlet) neighbour, where pmin_i = 0 makes it p_i (d/n0) sum r/r^2 w "
             "(symmetrised; doc/theory.md); beyond the paper");
  valid->set("Laplacian", "HL", "Laplacian model of the PPE (and of viscosity)",
             choices<LaplacianModel, 2>(Teuchos::tuple<std::string>("standard", "HL"),
                                     Teuchos::tuple<std::string>("2d/(lambda0 n0) sum phi_ij w_ij",
                                                                 "higher order: (1/n0) sum phi_ij (5-d) re/r^3"),
                                     Teuchos::tuple(LaplacianModel::Standard, LaplacianModel::HL), "Laplacian"));
  valid->set("Source", "HS", "Source term of the PPE",
             choices<SourceModel, 2>(Teuchos::tuple<std::string>("standard", "HS"),
                                  Teuchos::tuple<std::string>("(rho/dt^2)(n*-n0)/n0", "higher order: (rho/(n0 dt)) Dn/Dt"),
                                  Teuchos::tuple(SourceModel::Standard, SourceModel::HS), "Source"));
  valid->set("Free Surface Beta", 0.97, "a particle with n* < beta n0 is on the free surface (p = 0)", range(0.5, 1.0));
  valid->set("Free Surface Neighbor Ratio", 0.0,
             "0: off; b > 0: a particle with fewer than b N0 neighbours (all kinds within the number-density radius; "
             "N0 the full lattice's count) is on the free surface too, whatever its n* (Tanaka & Masunaga 2010): a "
             "droplet or a thin jet pressed against a wall, whose close pairs raise n* above beta n0 (doc/theory.md)",
             range(0.0, 1.0));
  valid->set("Free Surface Pressure", "zero",
             "Dirichlet value of a free-surface particle: zero at its centre (the paper), or hydrostatic: "
             "rho (d0/2) max(0, -g . n), n the outward normal from the number-density kernel, the pressure at the "
             "particle's centre half a spacing below the surface it represents; with CMPS (reference surface) this "
             "makes the surface particle's gradient exact on a lattice, which zero leaves at half; or gradient: "
             "(d0/2) max(0, -n . G), G the last step's pressure gradient corrected for the cut support (GC), the "
             "same value at rest that also follows the flow's acceleration (a dam's released face, a free jet: 0) "
             "(doc/theory.md)",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("zero", "hydrostatic", "gradient"))));
  valid->set("Wall Pressure", "extrapolated",
             "extrapolated: wall and dummy particles leave the PPE and take the pressure of the fluid around them "
             "plus the hydrostatic difference; the HS source carries the wall's flux with the Laplacian's pair "
             "coefficient (doc/theory.md). PPE: wall particles are PPE unknowns with their own source, as in "
             "theory.md's step 3",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("extrapolated", "PPE"))));
  valid->set("Wall Pressure Floor", false,
             "Wall Pressure = extrapolated: a solid particle whose extrapolated pressure is below the free-surface "
             "value 0 takes 0 (above the water line the hydrostatic extrapolation gives suction, doc/theory.md)");
  valid->set("Gradient Minimum Over", "all",
             "Gradient = standard: the neighbours whose pressure pmin_i is taken over: all kinds (Koshizuka & Oka) "
             "or fluid only (extrapolated solid pressures left out)",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("all", "fluid"))));
  valid->set("Error Compensating Source", false,
             "Source = HS only: ECS (Khayyer & Gotoh 2011) adds (rho/(n0 dt)) [|e| Dn/Dt + |dt Dn/Dt / n0| (n* - n0)/dt], "
             "e = (n* - n0)/n0: a density-error term whose coefficients follow the flow's own compression rate "
             "(doc/theory.md)");
  valid->set("Density Relaxation", 0.0,
             "gamma >= 0: adds gamma (rho/dt^2)(n*-n0)/n0 to the HS source (beyond the paper: a density-error "
             "restoring term in the spirit of ECS, Khayyer & Gotoh 2011; 0 = the paper's pure HS)",
             range(0.0, 1.0));
  valid->set("Gradient Kernel", "standard",
             "the pair weight of the pressure gradient (every Gradient model, GC's moment and the CMPS term in the "
             "PPE): standard, the MPS kernel re/r - 1 (the paper); wendland, q^2 (1 - q)^3 with q = r/re, the pair "
             "force of Wendland's C2 function, whose particle lattice stays stable under the repulsive pair forces "
             "of CMPS at re = 2.1 d0, where the standard kernel's shears apart (doc/theory.md; beyond the paper)",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("standard", "wendland"))));
  valid->set("Number Density re/d0", 2.1, "kernel radius of the number density, in d0", range(1.0, 5.0));
  valid->set("Gradient re/d0", 2.1, "kernel radius of the pressure gradient, in d0", range(1.0, 5.0));
  valid->set("Laplacian re/d0", 2.1, "kernel radius of the Laplacian (PPE and viscosity), in d0", range(1.0, 5.0));
  valid->set("Source re/d0", 2.1, "kernel radius of the HS source (Dn/Dt), in d0", range(1.0, 5.0));
  ParameterList& col = valid->sublist("Collision", false,
                                      "Koshizuka's collision model between fluid particles: keeps close, approaching "
                                      "fluid pairs apart (fluid against solids: Wall Contact)");
  col.set("Enabled", false, "apply it after the pressure correction");
  col.set("Distance re/d0", 0.5, "fluid pairs closer than this (in d0) that approach each other collide",
          range(0.05, 1.0));
  col.set("Restitution", 0.2, "coefficient of restitution of the normal velocity", range(0.0, 1.0));
  ParameterList& wall = valid->sublist("Wall Contact", false,
                                       "the kinematic no-penetration condition at solids, for every scheme: a fluid "
                                       "particle close to a wall or dummy particle and approaching it loses the "
                                       "approaching normal velocity, as in the collision model (a free-surface "
                                       "particle has the Dirichlet pressure, so pressure alone does not stop it; "
                                       "doc/theory.md)");
  wall.set("Enabled", true, "apply it after the pressure correction (off only to study what pressure alone does)");
  wall.set("Distance re/d0", 0.8,
           "a fluid particle closer than this (in d0) to a wall or dummy particle, approaching it, collides "
           "(fluid next to a wall sits 1 d0 from the wall layer)",
           range(0.05, 1.0));
  wall.set("Restitution", 0.2, "coefficient of restitution of the normal velocity", range(0.0, 1.0));
  ParameterList& ds = valid->sublist("Dynamic Stabilization", false,
                                     "DS (Tsuruta, Khayyer & Gotoh 2013): pairs closer than a distance get the "
                                     "separating velocity that brings them back to it in one step, shared by mass "
                                     "(momentum-conserving; doc/theory.md)");
  ds.set("Enabled", false, "apply it after the pressure correction (and after collisions)");
  ds.set("Distance re/d0", 0.8, "d_DS in d0: only pairs closer than this are touched", range(0.05, 1.0));
  ParameterList& sh = valid->sublist("Particle Shifting", false,
                                     "Lind et al. 2012 with Skillen et al. 2013's coefficient: dr = -A re |u| dt gradC, "
                                     "tangential only on the free surface, velocity carried by a Taylor step "
                                     "(doc/theory.md)");
  sh.set("Enabled", false, "shift fluid particles at the end of each step");
  sh.set("Coefficient", 1.0, "A of dr = -A re |u| dt gradC", range(0.0, 10.0));
  sh.set("Maximum Shift re/d0", 0.1, "cap of one step's shift, in d0", range(0.0, 0.5));
  ParameterList& visc = valid->sublist("Viscosity", false, "Viscous term nu lap u (off in the paper's verifications)");
  visc.set("Enabled", false, "add nu lap u to the explicit step");
  visc.set("Kinematic Viscosity", 1.0e-6, "nu [m^2/s]", range(0.0, 1.0));
  return valid;
}

/// What both offset couplings of the PPE are derived for (doc/theory.md, "The CMPS term in the PPE").
static void check_offset_coupling(const ParameterList& list, const std::string& why, const std::string& option) {
  if (list.get<std::string>("Source") != "HS" || list.get<std::string>("Wall Pressure") != "extrapolated" ||
      list.get<bool>("Gradient Correction"))
    throw std::invalid_argument(why + "derived for the HS source, extrapolated wall pressures and no gradient "
                                "correction; valid: Source = HS, Wall Pressure = extrapolated, Gradient Correction = "
                                "false, or " + option + " = false");
  if (list.get<double>("Source re/d0") > list.get<double>("Laplacian re/d0"))
    throw std::invalid_argument(why + "within the Laplacian's stencil, but Scheme/Source re/d0 > Scheme/Laplacian "
                                "re/d0; valid: Source re/d0 <= Laplacian re/d0, or " + option + " = false");
}

void Scheme::check_combinations(const ParameterList& list) {
  if (list.get<bool>("Error Compensating Source") && list.get<std::string>("Source") != "HS")
    throw std::invalid_argument("Scheme/Error Compensating Source = true adds to the HS source, but Scheme/Source = " +
                                list.get<std::string>("Source") + "; valid: Source = HS, or Error Compensating Source = false");
  if (list.get<bool>("CMPS Offset In PPE")) {
    const std::string why = "Scheme/CMPS Offset In PPE = true adds the divergence of CMPS's term 2 p_i G_i to the PPE, ";
    if (list.get<std::string>("Gradient") != "CMPS")
      throw std::invalid_argument(why + "but Scheme/Gradient = " + list.get<std::string>("Gradient") +
                                  "; valid: Gradient = CMPS, or CMPS Offset In PPE = false");
    if (list.get<std::string>("CMPS Reference") != "surface")
      throw std::invalid_argument(why + "which needs C = 0, but Scheme/CMPS Reference = " +
                                  list.get<std::string>("CMPS Reference") +
                                  "; valid: CMPS Reference = surface, or CMPS Offset In PPE = false");
    check_offset_coupling(list, why, "CMPS Offset In PPE");
  }
  if (list.get<bool>("Standard Offset In PPE")) {
    const std::string why = "Scheme/Standard Offset In PPE = true adds the divergence of the standard gradient's "
                            "term p_i G_i beside the free surface to the PPE, ";
    if (list.get<std::string>("Gradient") != "standard")
      throw std::invalid_argument(why + "but Scheme/Gradient = " + list.get<std::string>("Gradient") +
                                  "; valid: Gradient = standard, or Standard Offset In PPE = false");
    if (list.get<std::string>("Free Surface Pressure") != "zero")
      throw std::invalid_argument(why + "which needs p = 0 on the surface (then pmin_i = 0 beside it), but "
                                  "Scheme/Free Surface Pressure = " + list.get<std::string>("Free Surface Pressure") +
                                  "; valid: Free Surface Pressure = zero, or Standard Offset In PPE = false");
    check_offset_coupling(list, why, "Standard Offset In PPE");
  }
  if (list.get<std::string>("Gradient Correction Scope") != "all" && !list.get<bool>("Gradient Correction"))
    throw std::invalid_argument("Scheme/Gradient Correction Scope = " + list.get<std::string>("Gradient Correction Scope") +
                                " has no effect with Scheme/Gradient Correction = false; valid: enable Gradient "
                                "Correction, or leave the scope at all");
}

Scheme Scheme::from_parameters(ParameterList& list, double d0) {
  list.validateParametersAndSetDefaults(*getValidParameters());
  check_combinations(list);
  Scheme s;
  s.gradient = Teuchos::getIntegralValue<GradientModel>(list, "Gradient");
  s.laplacian = Teuchos::getIntegralValue<LaplacianModel>(list, "Laplacian");
  s.source = Teuchos::getIntegralValue<SourceModel>(list, "Source");
  s.cmps_surface_reference = list.get<std::string>("CMPS Reference") == "surface";
  s.cmps_clip_negative = list.get<std::string>("CMPS Negative Pressure") == "clip";
  s.cmps_offset_scale = list.get<double>("CMPS Offset Scale");
  s.gradient_wendland = list.get<std::string>("Gradient Kernel") == "wendland";
  s.gradient_correction = list.get<bool>("Gradient Correction");
  s.cmps_offset_in_ppe = list.get<bool>("CMPS Offset In PPE");
  s.standard_offset_in_ppe = list.get<bool>("Standard Offset In PPE");
  s.gc_max_condition = list.get<double>("Gradient Correction Max Condition");
  s.gc_surface_only = list.get<std::string>("Gradient Correction Scope") == "surface";
  s.beta = list.get<double>("Free Surface Beta");
  s.neighbor_beta = list.get<double>("Free Surface Neighbor Ratio");
  s.surface_pressure_hydrostatic = list.get<std::string>("Free Surface Pressure") == "hydrostatic";
  s.surface_pressure_gradient = list.get<std::string>("Free Surface Pressure") == "gradient";
  s.density_relaxation = list.get<double>("Density Relaxation");
  s.ecs = list.get<bool>("Error Compensating Source");
  s.walls_in_ppe = list.get<std::string>("Wall Pressure") == "PPE";
  s.solid_pressure_floor = list.get<bool>("Wall Pressure Floor");
  s.pmin_fluid_only = list.get<std::string>("Gradient Minimum Over") == "fluid";
  s.re_number_density = list.get<double>("Number Density re/d0") * d0;
  s.re_gradient = list.get<double>("Gradient re/d0") * d0;
  s.re_laplacian = list.get<double>("Laplacian re/d0") * d0;
  s.re_source = list.get<double>("Source re/d0") * d0;
  s.collision = list.sublist("Collision").get<bool>("Enabled");
  s.collision_distance = list.sublist("Collision").get<double>("Distance re/d0") * d0;
  s.collision_restitution = list.sublist("Collision").get<double>("Restitution");
  s.wall_contact = list.sublist("Wall Contact").get<bool>("Enabled");
  s.wall_contact_distance = list.sublist("Wall Contact").get<double>("Distance re/d0") * d0;
  s.wall_contact_restitution = list.sublist("Wall Contact").get<double>("Restitution");
  s.stabilization = list.sublist("Dynamic Stabilization").get<bool>("Enabled");
  s.stabilization_distance = list.sublist("Dynamic Stabilization").get<double>("Distance re/d0") * d0;
  s.shifting = list.sublist("Particle Shifting").get<bool>("Enabled");
  s.shifting_coefficient = list.sublist("Particle Shifting").get<double>("Coefficient");
  s.shifting_max = list.sublist("Particle Shifting").get<double>("Maximum Shift re/d0") * d0;
  s.viscosity = list.sublist("Viscosity").get<bool>("Enabled");
  s.nu = list.sublist("Viscosity").get<double>("Kinematic Viscosity");
  return s;
}

double Scheme::max_radius() const {
  return std::max({re_number_density, re_gradient, re_laplacian, re_source});
}

std::string Scheme::name() const {
  std::string s = gradient == GradientModel::Standard
                      ? "MPS"
                      : (gradient == GradientModel::CMPS ? "CMPS"
                                                         : (gradient == GradientModel::Difference ? "MPS(difference)"
                                                                                                  : "CMPS(local-min)"));
  if (gradient_wendland) s += "(W)";  // the Wendland-derived gradient weight
  if (gradient_correction) s += "-GC";
  if (source == SourceModel::HS) s += "-HS";
  if (laplacian == LaplacianModel::HL) s += "-HL";
  return s;
}

}  // namespace mpsflow
