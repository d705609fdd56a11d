/// One snapshot file written by 1, 2 or 3 ranks at once (parallel HDF5, run under mpirun), read back as a
/// one-rank file is read: the same datasets and shapes as the file write_hdf5 writes from all the particles on
/// one rank, every id once with its own position, a rank with no particles included.
/// Catches: overlapping or missing hyperslabs, a wrong offset, an empty rank that hangs or writes garbage.
#include "TestSupport.hpp"

#include <filesystem>
#include <map>
#include <vector>

#include "mpsflow/io/Hdf5.hpp"

using namespace mpsflow;

namespace {
int g_rank = 0;
double coord(long long id, int k) { return 0.001 * double(id) + 10.0 * k; }

/// Rank r holds ids r, r + size, ... except rank 1 of 3, which holds none (its ids go to rank 0).
std::vector<long long> ids_of(int rank, int size, long long total) {
  std::vector<long long> ids;
  for (long long id = 0; id < total; ++id) {
    int owner = int(id % size);
    if (size == 3 && owner == 1) owner = 0;
    if (owner == rank) ids.push_back(id);
  }
  return ids;
}

std::vector<io::Dataset> datasets(const std::vector<long long>& ids) {
  io::Dataset pos("position", ids.size(), 3), id("id", ids.size());
  for (long long i : ids) {
    for (int k = 0; k < 3; ++k) pos.doubles.push_back(coord(i, k));
    id.ints.push_back(i);
  }
  return {pos, id};
}
}  // namespace

int main(int argc, char** argv) {
  test::Session session(argc, argv, 1);
  int size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const long long total = 1001;
  const std::string par = "out/hdf5_collective_np" + std::to_string(size) + ".h5";
  const std::string one = "out/hdf5_collective_one_rank_np" + std::to_string(size) + ".h5";
  if (g_rank == 0) std::filesystem::create_directories("out");
  MPI_Barrier(MPI_COMM_WORLD);
  if (g_rank == 0) {
    std::vector<long long> all;
    for (long long i = 0; i < total; ++i) all.push_back(i);
    io::write_hdf5(one, datasets(all), 0.25, 7);
  }
  io::write_hdf5_collective(par, MPI_COMM_WORLD, datasets(ids_of(g_rank, size, total)), 0.25, 7);
  MPI_Barrier(MPI_COMM_WORLD);
  bool ok = true;
  std::string why;
  if (g_rank == 0) {
    size_t r1, c1, r2, c2, ri, ci, ri1, ci1;
    const auto x1 = io::read_hdf5_doubles(one, "position", &r1, &c1);
    const auto x2 = io::read_hdf5_doubles(par, "position", &r2, &c2);
    const auto id2 = io::read_hdf5_doubles(par, "id", &ri, &ci);
    io::read_hdf5_doubles(one, "id", &ri1, &ci1);
    ok = r1 == r2 && c1 == c2 && ri == ri1 && ci == ci1 && r2 == size_t(total) && c2 == 3 && ri == size_t(total);
    if (!ok) why = "shapes differ";
    std::map<long long, int> seen;
    for (size_t s = 0; ok && s < ri; ++s) {
      const long long i = (long long)id2[s];
      ++seen[i];
      for (int k = 0; k < 3; ++k) ok = ok && x2[s * 3 + k] == coord(i, k);
      if (!ok) why = "id " + std::to_string(i) + " has another particle's position";
    }
    ok = ok && seen.size() == size_t(total) && seen.begin()->first == 0 && seen.rbegin()->first == total - 1;
    for (const auto& e : seen) ok = ok && e.second == 1;
  }
  test::check_all_ranks(ok, "a snapshot written by " + std::to_string(size) + " rank(s) at once (one of them empty on 3) reads as "
                "the one-rank file: same shapes, every id once with its own position" + (ok ? "" : " (" + why + ")"));
  return session.result();
}
