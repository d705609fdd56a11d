/// The scene's lattice against its walls: a water block that reaches a tank wall fills the tank up to the wall's
/// first layer, one spacing from it, whatever the tank's size in spacings (a whole number, or a fraction of one
/// below, at or above a half). Catches the tank rounded to the nearest whole number of cells, which at 80.5 d0
/// (SPHERIC Test 2's 3.22 m at d0 = 0.04 m) left an empty layer between the reservoir and its back wall.
#include <algorithm>
#include <cmath>
#include <string>

#include "TestSupport.hpp"
#include "mpsflow/scene/Scene.hpp"

using namespace mpsflow;

/// A tank `cells` spacings long (x) and 20 high, open, with water from x = 0.3 L to the far wall, 10 d0 deep;
/// in 3D 6 d0 wide. Returns the largest gap along x between a fluid particle and the next particle beyond it,
/// over the fluid particles of the block's last column, and checks the count of fluid particles.
void gap_to_wall(int dim, double length_in_d0) {
  const double d0 = 0.04;
  SceneDescription s;
  s.d0 = d0;
  const double L = length_in_d0 * d0, H = 20 * d0, W = 6 * d0;
  s.tank_size = {L, dim == 3 ? W : H, dim == 3 ? H : 0.0};
  const double depth = 10 * d0;
  s.water.push_back({{0.3 * L, 0, 0}, {L, dim == 3 ? W : depth, dim == 3 ? depth : 0.0}, "Scene/Water"});
  const HostParticles h = build_particles(s, dim, 2.1 * d0);
  const int up = dim == 3 ? 2 : 1;
  // in 3D, between the side walls: theirs run along x past the tank's end
  auto inside_across = [&](size_t i) { return dim == 2 || (h.x[3 * i + 1] > 0.0 && h.x[3 * i + 1] < W); };
  double last_fluid = -1e300, first_solid_beyond = 1e300;
  for (size_t i = 0; i < h.size(); ++i) {
    const double x = h.x[3 * i], z = h.x[3 * i + up];
    if (!(z > 0.0 && z < depth) || !inside_across(i)) continue;  // the water's rows
    if (h.kind[i] == kind_id(Kind::Fluid)) last_fluid = std::max(last_fluid, x);
  }
  for (size_t i = 0; i < h.size(); ++i) {
    const double x = h.x[3 * i], z = h.x[3 * i + up];
    if (!(z > 0.0 && z < depth) || !inside_across(i) || h.kind[i] == kind_id(Kind::Fluid)) continue;
    if (x > last_fluid) first_solid_beyond = std::min(first_solid_beyond, x);
  }
  const std::string name = std::to_string(dim) + "D tank " + test::str(length_in_d0) + " d0 long";
  const double gap = (first_solid_beyond - last_fluid) / d0;
  std::cout << "  " << name << ": cells " << tank_cells(L, d0) << ", last fluid column at x = " << last_fluid
            << " m, the wall's first layer " << gap << " d0 beyond it\n";
  test::check(std::abs(gap - 1.0) < 1e-9, name + ": the wall's first layer is one spacing beyond the water");
  test::check(first_solid_beyond > L - 1e-9 && first_solid_beyond < L + d0 - 1e-9,
              name + ": the wall's first layer lies on or beyond the tank's face, less than a spacing beyond it");
}

int main(int argc, char** argv) {
  test::Session session(argc, argv);
  test::check(tank_cells(3.22, 0.04) == 80, "3.22 m at 0.04 m: 80 cells (80.5 spacings)");
  test::check(tank_cells(3.22, 0.02) == 161, "3.22 m at 0.02 m: 161 cells (a whole number)");
  test::check(tank_cells(0.584, 0.004) == 146, "0.584 m at 4 mm: 146 cells");
  test::check(tank_cells(1.0, 0.03) == 33, "1 m at 0.03 m: 33 cells (33.3 spacings)");
  test::check(tank_cells(1.0, 0.0375) == 27, "1 m at 0.0375 m: 27 cells (26.7 spacings)");
  for (int dim : {2, 3})
    for (double cells : {60.0, 60.3, 60.5, 60.7}) gap_to_wall(dim, cells);
  return session.result();
}
