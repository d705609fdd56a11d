#include "mpsflow/scene/Scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Teuchos_Array.hpp>
#include <Teuchos_StandardParameterEntryValidators.hpp>
#include <cmath>
#include <random>
#include <stdexcept>

namespace mpsflow {

using Teuchos::Array;
using Teuchos::ParameterList;
using Teuchos::RCP;
using Teuchos::rcp;

namespace {
RCP<Teuchos::EnhancedNumberValidator<double>> range(double lo, double hi) {
  return rcp(new Teuchos::EnhancedNumberValidator<double>(lo, hi));
}
std::array<double, 3> vec3(const ParameterList& l, const std::string& name, int dim) {
  const Array<double> a = l.get<Array<double>>(name);
  if (int(a.size()) != dim)
    throw std::invalid_argument("Scene: \"" + l.name() + "/" + name + "\" needs " + std::to_string(dim) +
                                " components (the case's Dimension), got " + std::to_string(a.size()));
  std::array<double, 3> v{0, 0, 0};
  for (int k = 0; k < dim; ++k) v[k] = a[k];
  return v;
}
}  // namespace

double Gravity::factor(double t) const {
  if (!excited) return 1.0;
  const double pi = 3.14159265358979323846;
  return 1.0 + amplitude * std::sin(2.0 * pi * t / period) * std::exp(growth * pi * t / period);
}

RCP<const ParameterList> Gravity::getValidParameters() {
  static RCP<ParameterList> valid;
  if (!valid.is_null()) return valid;
  valid = rcp(new ParameterList("Gravity"));
  valid->set("Type", "constant", "constant g, or the paper's excited sinusoid g (1 + a sin(2 pi t/T) exp(c pi t/T))",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("constant", "excited-sinusoid"))));
  valid->set("Acceleration", Array<double>(Teuchos::tuple<double>(0.0, 0.0, -9.81)),
             "g [m/s^2], one component per dimension (2D: x, z)");
  valid->set("Period", 0.02, "T [s] of the excitation", range(1e-6, 1e6));
  valid->set("Amplitude Ratio", 0.5, "a of the excitation", range(0.0, 100.0));
  valid->set("Growth Rate", 0.03, "c of the excitation (exp(c pi t / T))", range(-100.0, 100.0));
  return valid;
}

Gravity Gravity::from_parameters(ParameterList& list) {
  list.validateParametersAndSetDefaults(*getValidParameters());
  Gravity g;
  g.excited = list.get<std::string>("Type") == "excited-sinusoid";
  const Array<double> a = list.get<Array<double>>("Acceleration");
  for (int k = 0; k < 3 && k < int(a.size()); ++k) g.g[k] = a[k];
  g.period = list.get<double>("Period");
  g.amplitude = list.get<double>("Amplitude Ratio");
  g.growth = list.get<double>("Growth Rate");
  return g;
}

RCP<const ParameterList> SceneDescription::getValidParameters() {
  static RCP<ParameterList> valid;
  if (!valid.is_null()) return valid;
  valid = rcp(new ParameterList("Scene"));
  valid->set("Particle Spacing", 0.01, "d0 [m]", range(1e-6, 10.0));
  ParameterList& tank = valid->sublist("Tank", false, "a box of wall and dummy particles around the fluid");
  tank.set("Lower Corner", Array<double>(Teuchos::tuple<double>(0.0, 0.0, 0.0)), "inner lower corner [m]");
  tank.set("Size", Array<double>(Teuchos::tuple<double>(1.0, 1.0, 1.0)), "inner size [m]");
  tank.set("Open Top", true, "no lid");
  tank.set("Wall Layers", 1, "layers of wall particles (PPE unknowns)",
           rcp(new Teuchos::EnhancedNumberValidator<int>(1, 4)));
  tank.set("Dummy Layers", -1, "layers of dummy particles outside the walls; -1: enough to cover the largest re",
           rcp(new Teuchos::EnhancedNumberValidator<int>(-1, 8)));
  ParameterList& water = valid->sublist("Water", false, "the fluid block at rest");
  water.set("Lower Corner", Array<double>(Teuchos::tuple<double>(0.0, 0.0, 0.0)), "[m]");
  water.set("Upper Corner", Array<double>(Teuchos::tuple<double>(1.0, 1.0, 0.5)), "[m]");
  valid->sublist("Obstacles", false,
                  "solid boxes standing in the tank, one sublist each with Lower Corner and Upper Corner [m]; "
                  "each is a shell of one wall layer and the tank's dummy layers, with no particles inside");
  ParameterList& gate = valid->sublist("Gate", false,
                                      "a door that holds the water and is lifted from t = 0 (off by default: the water is "
                                      "released at once)");
  gate.set("Enabled", false, "build the gate and lift it");
  gate.set("Lower Corner", Array<double>(Teuchos::tuple<double>(0.0, 0.0, 0.0)), "[m]");
  gate.set("Upper Corner", Array<double>(Teuchos::tuple<double>(0.0, 0.0, 0.0)), "[m]");
  gate.set("Speed", 1.0, "upward speed of the gate from t = 0 [m/s]", range(1e-6, 1e6));
  gate.set("Travel", 0.0, "how far the gate rises before it stops [m]; 0: its own height", range(0.0, 1e6));
  ParameterList& pert = valid->sublist("Perturbation", false, "irregular start: displace some fluid particles");
  pert.set("Enabled", false, "displace a fraction of the fluid particles by +-amplitude in the horizontal axes");
  pert.set("Fraction", 0.5, "share of fluid particles displaced", range(0.0, 1.0));
  pert.set("Amplitude", 0.05, "displacement in d0", range(0.0, 0.5));
  pert.set("Seed", 1, "random seed (the same seed gives the same start)");
  valid->sublist("Gravity", false, "body force").setParameters(*Gravity::getValidParameters());
  return valid;
}

void SceneDescription::validate(ParameterList& list) {
  ParameterList obstacles = list.sublist("Obstacles");
  list.remove("Obstacles");
  list.validateParametersAndSetDefaults(*getValidParameters());
  for (auto it = obstacles.begin(); it != obstacles.end(); ++it) {
    const std::string& name = obstacles.name(it);
    if (!obstacles.isSublist(name))
      throw std::invalid_argument("Scene/Obstacles/" + name + " must be a sublist with Lower Corner and Upper Corner");
    ParameterList valid_box;
    valid_box.set("Lower Corner", Array<double>(), "[m]");
    valid_box.set("Upper Corner", Array<double>(), "[m]");
    ParameterList& box = obstacles.sublist(name);
    box.validateParameters(valid_box);
    if (!box.isParameter("Lower Corner") || !box.isParameter("Upper Corner"))
      throw std::invalid_argument("Scene/Obstacles/" + name + " needs Lower Corner and Upper Corner");
  }
  list.sublist("Obstacles").setParameters(obstacles);
}

SceneDescription SceneDescription::from_parameters(ParameterList& list, int dim) {
  validate(list);
  SceneDescription s;
  s.d0 = list.get<double>("Particle Spacing");
  ParameterList& tank = list.sublist("Tank");
  s.tank_lo = vec3(tank, "Lower Corner", dim);
  s.tank_size = vec3(tank, "Size", dim);
  s.open_top = tank.get<bool>("Open Top");
  s.wall_layers = tank.get<int>("Wall Layers");
  s.dummy_layers = tank.get<int>("Dummy Layers");
  ParameterList& water = list.sublist("Water");
  s.water.push_back({vec3(water, "Lower Corner", dim), vec3(water, "Upper Corner", dim), "Scene/Water"});
  ParameterList& obstacles = list.sublist("Obstacles");
  for (auto it = obstacles.begin(); it != obstacles.end(); ++it) {
    ParameterList& box = obstacles.sublist(obstacles.name(it));
    s.boxes.push_back({vec3(box, "Lower Corner", dim), vec3(box, "Upper Corner", dim),
                       "Scene/Obstacles/" + obstacles.name(it)});
  }
  ParameterList& gate = list.sublist("Gate");
  s.gate.enabled = gate.get<bool>("Enabled");
  if (s.gate.enabled) {
    s.gate.box.lo = vec3(gate, "Lower Corner", dim);
    s.gate.box.hi = vec3(gate, "Upper Corner", dim);
    s.gate.speed = gate.get<double>("Speed");
    const double travel = gate.get<double>("Travel");
    s.gate.travel = travel > 0.0 ? travel : s.gate.box.hi[dim - 1] - s.gate.box.lo[dim - 1];
  }
  ParameterList& pert = list.sublist("Perturbation");
  s.perturb = pert.get<bool>("Enabled");
  s.perturb_fraction = pert.get<double>("Fraction");
  s.perturb_amplitude = pert.get<double>("Amplitude");
  s.perturb_seed = unsigned(pert.get<int>("Seed"));
  return s;
}

void SceneDescription::check_geometry(int dim) const {
  const char* axis = "xyz";
  auto fmt = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  for (int k = 0; k < dim; ++k)
    if (!(tank_size[k] > 0.0) || !std::isfinite(tank_size[k]))
      throw std::invalid_argument(std::string("\"Scene/Tank/Size\" must be positive in every direction; ") + axis[k] +
                                  " = " + fmt(tank_size[k]));
  auto check_box = [&](const Block& b, const std::string& entry, bool needs_particles) {
    for (int k = 0; k < dim; ++k) {
      const double lo = b.lo[k], hi = b.hi[k], tlo = tank_lo[k], thi = tank_lo[k] + tank_size[k];
      const double eps = 1e-9 * std::max(1.0, std::abs(thi));
      if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo))
        throw std::invalid_argument("\"" + entry + "\": Upper Corner must exceed Lower Corner in every direction; " +
                                    axis[k] + ": " + fmt(lo) + " to " + fmt(hi));
      if (lo < tlo - eps || hi > thi + eps)
        throw std::invalid_argument("\"" + entry + "\" lies outside the tank; " + axis[k] + ": " + fmt(lo) + " to " +
                                    fmt(hi) + " m, the tank's inside " + fmt(tlo) + " to " + fmt(thi) + " m");
      if (needs_particles && hi - lo < d0 * (1.0 - 1e-9))
        throw std::invalid_argument("\"Scene/Particle Spacing\" = " + fmt(d0) + " m is larger than \"" + entry +
                                    "\" (" + fmt(hi - lo) + " m in " + axis[k] + "): no fluid particle would be made");
    }
  };
  for (const Block& w : water) check_box(w, w.name, true);
  for (const Block& b : boxes) check_box(b, b.name, false);
  if (gate.enabled) check_box(gate.box, gate.box.name, false);
  // Solids may touch but not overlap each other or the water (fluid would be made inside a solid).
  auto overlap = [&](const Block& a, const Block& b) {
    for (int k = 0; k < dim; ++k) {
      const double eps = 1e-9 * std::max(1.0, std::abs(a.hi[k]));
      if (std::min(a.hi[k], b.hi[k]) - std::max(a.lo[k], b.lo[k]) <= eps) return false;
    }
    return true;
  };
  auto where = [&](const Block& b) {
    std::string out;
    for (int k = 0; k < dim; ++k) out += std::string(k ? ", " : "") + axis[k] + " " + fmt(b.lo[k]) + " to " + fmt(b.hi[k]);
    return out;
  };
  std::vector<Block> solids = boxes;  // the gate may neither hold water nor cut an obstacle
  if (gate.enabled) solids.push_back(gate.box);
  for (size_t i = 0; i < solids.size(); ++i) {
    for (const Block& w : water)
      if (overlap(solids[i], w))
        throw std::invalid_argument("\"" + solids[i].name + "\" (" + where(solids[i]) + " m) overlaps \"" + w.name +
                                    "\" (" + where(w) + " m): water would be made inside a solid; valid: boxes apart");
    for (size_t j = i + 1; j < solids.size(); ++j)
      if (overlap(solids[i], solids[j]))
        throw std::invalid_argument("\"" + solids[i].name + "\" (" + where(solids[i]) + " m) overlaps \"" +
                                    solids[j].name + "\" (" + where(solids[j]) + " m); valid: obstacles that do not overlap");
  }
}

double SceneDescription::estimate_particles(int dim, double max_radius) const {
  const int dummy = dummy_layers >= 0 ? dummy_layers : std::max(0, int(std::ceil(max_radius / d0 - 1e-9)) - 1);
  const int layers = wall_layers + dummy;
  double fluid = 0.0;
  for (const Block& w : water) {
    double v = 1.0;
    for (int k = 0; k < dim; ++k) v *= std::floor((w.hi[k] - w.lo[k]) / d0 + 1e-9);
    fluid += v;
  }
  double inner = 1.0, outer = 1.0;
  for (int k = 0; k < dim; ++k) {
    const double cells = tank_cells(tank_size[k], d0);
    inner *= cells;
    outer *= cells + 2.0 * layers;
  }
  double gate_volume = gate.enabled ? 1.0 : 0.0;  // an upper bound: the gate's box full of particles
  for (int k = 0; k < dim && gate.enabled; ++k) gate_volume *= std::ceil((gate.box.hi[k] - gate.box.lo[k]) / d0 + 1e-9);
  return fluid + (outer - inner) + gate_volume;
}

size_t HostParticles::count(Kind k) const {
  size_t c = 0;
  for (int v : kind) c += v == kind_id(k);
  return c;
}

namespace {
/// Depth in layers of a lattice point inside an obstacle, counted from the faces that lie inside the tank
/// (a face on the tank floor or wall is covered by the tank's own layers); -1 when outside every box.
int box_layer(const SceneDescription& s, const double* p, int dim, double d0) {
  int best = -1;
  for (const auto& b : s.boxes) {
    bool inside = true;
    for (int k = 0; k < dim; ++k) inside = inside && p[k] > b.lo[k] && p[k] < b.hi[k];
    if (!inside) continue;
    double depth = 1e300;
    for (int k = 0; k < dim; ++k) {
      const double tank_lo = s.tank_lo[k], tank_hi = s.tank_lo[k] + s.tank_size[k];
      if (b.lo[k] > tank_lo + 0.5 * d0) depth = std::min(depth, p[k] - b.lo[k]);
      if (b.hi[k] < tank_hi - 0.5 * d0) depth = std::min(depth, b.hi[k] - p[k]);
    }
    const int layer = int(std::floor(depth / d0));
    best = best < 0 ? layer : std::min(best, layer);
  }
  return best;
}

/// The gate's particles, appended: the lattice points inside its box, a wall layer and dummy layers inward from
/// every face that does not lie on a side wall of the tank (its bottom face too, which lifts off the floor),
/// hollow beyond.
void add_gate(const SceneDescription& s, int dim, int layers, HostParticles& h) {
  const double d0 = s.d0;
  const auto& b = s.gate.box;
  const int up = dim - 1;
  h.gate_begin = (long long)h.size();
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int k = 0; k < dim; ++k) {
    lo[k] = int(std::floor((b.lo[k] - s.tank_lo[k]) / d0 - 0.5 + 1e-9));
    hi[k] = int(std::ceil((b.hi[k] - s.tank_lo[k]) / d0 - 0.5 - 1e-9));
  }
  int c[3] = {0, 0, 0};
  for (c[2] = lo[2]; c[2] <= hi[2]; ++c[2])
    for (c[1] = lo[1]; c[1] <= hi[1]; ++c[1])
      for (c[0] = lo[0]; c[0] <= hi[0]; ++c[0]) {
        double p[3] = {0, 0, 0};
        bool inside = true;
        double depth = 1e300;
        for (int k = 0; k < dim; ++k) {
          p[k] = s.tank_lo[k] + (c[k] + 0.5) * d0;
          inside = inside && p[k] > b.lo[k] && p[k] < b.hi[k];
          const double tank_lo = s.tank_lo[k], tank_hi = s.tank_lo[k] + s.tank_size[k];
          if (k == up || b.lo[k] > tank_lo + 0.5 * d0) depth = std::min(depth, p[k] - b.lo[k]);
          if (k == up || b.hi[k] < tank_hi - 0.5 * d0) depth = std::min(depth, b.hi[k] - p[k]);
        }
        if (!inside) continue;
        const int layer = int(std::floor(depth / d0));
        if (layer >= layers) continue;
        h.x.insert(h.x.end(), p, p + 3);
        h.kind.push_back(layer < s.wall_layers ? kind_id(Kind::Wall) : kind_id(Kind::Dummy));
      }
}
}  // namespace

int tank_cells(double size, double d0) {
  // The cells (k + 1/2) d0 < size, less a rounding margin: the first wall layer then lies d0 beyond the last
  // lattice point inside the tank, which a water block reaching that wall fills. Rounding size / d0 to the
  // nearest integer instead put a tank of 80.5 d0 (SPHERIC Test 2's 3.22 m at d0 = 0.04 m) at 81 cells: an empty
  // layer between the water and the wall, a free surface (p = 0) along the wall behind the reservoir.
  return std::max(1, int(std::ceil(size / d0 - 0.5 - 1e-9)));
}

HostParticles build_particles(const SceneDescription& s, int dim, double max_radius) {
  const double d0 = s.d0;
  const int dummy = s.dummy_layers >= 0 ? s.dummy_layers : std::max(0, int(std::ceil(max_radius / d0 - 1e-9)) - 1);
  const int layers = s.wall_layers + dummy;
  int cells[3] = {1, 1, 1};
  for (int k = 0; k < dim; ++k) cells[k] = tank_cells(s.tank_size[k], d0);
  HostParticles h;
  const int up = dim - 1;  // vertical axis
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int k = 0; k < dim; ++k) {
    lo[k] = -layers;
    hi[k] = cells[k] + layers;
  }
  if (s.open_top) hi[up] = cells[up];
  int c[3] = {0, 0, 0};
  for (c[2] = lo[2]; c[2] < std::max(hi[2], lo[2] + 1); ++c[2])
    for (c[1] = lo[1]; c[1] < std::max(hi[1], lo[1] + 1); ++c[1])
      for (c[0] = lo[0]; c[0] < hi[0]; ++c[0]) {
        int outside = -1;  // how many layers outside the inner box (-1: inside)
        double p[3] = {0, 0, 0};
        for (int k = 0; k < dim; ++k) {
          p[k] = s.tank_lo[k] + (c[k] + 0.5) * d0;
          const int o = c[k] < 0 ? -c[k] - 1 : (c[k] >= cells[k] ? c[k] - cells[k] : -1);
          outside = std::max(outside, o);
        }
        int kind;
        const int in_box = box_layer(s, p, dim, d0);
        if (outside >= 0) {
          kind = outside < s.wall_layers ? kind_id(Kind::Wall) : kind_id(Kind::Dummy);
        } else if (in_box >= 0) {
          if (in_box >= layers) continue;  // hollow: nothing reaches this deep
          kind = in_box < s.wall_layers ? kind_id(Kind::Wall) : kind_id(Kind::Dummy);
        } else {
          bool in_water = false;
          for (const auto& b : s.water) {
            bool in = true;
            for (int k = 0; k < dim; ++k) in = in && p[k] > b.lo[k] && p[k] < b.hi[k];
            in_water = in_water || in;
          }
          if (!in_water) continue;
          kind = kind_id(Kind::Fluid);
        }
        h.x.insert(h.x.end(), p, p + 3);
        h.kind.push_back(kind);
      }
  if (s.gate.enabled) add_gate(s, dim, layers, h);
  if (s.perturb) {
    std::mt19937 rng(s.perturb_seed);
    std::uniform_real_distribution<double> pick(0.0, 1.0);
    const double a = s.perturb_amplitude * d0;
    for (size_t i = 0; i < h.size(); ++i) {
      if (h.kind[i] != kind_id(Kind::Fluid)) continue;
      if (pick(rng) >= s.perturb_fraction) continue;
      for (int k = 0; k < std::max(1, dim - 1); ++k) h.x[3 * i + k] += pick(rng) < 0.5 ? -a : a;  // horizontal axes
    }
  }
  return h;
}

}  // namespace mpsflow
