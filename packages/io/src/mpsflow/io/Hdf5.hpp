#pragma once
/// \file Hdf5.hpp
/// \brief HDF5 files that ParaView (through XDMF) and Python (h5py) open: particle snapshots, time series.
#include <mpi.h>

#include <string>
#include <vector>

namespace mpsflow::io {

/// One named dataset: rows x cols doubles, or integers when ints is filled.
struct Dataset {
  Dataset(std::string n, size_t r, size_t c = 1) : name(std::move(n)), rows(r), cols(c) {}
  std::string name;
  size_t rows = 0, cols = 1;
  std::vector<double> doubles;
  std::vector<long long> ints;
};

/// Writes datasets into a new file (replacing it), with scalar attributes "time" and "step" on the root.
void write_hdf5(const std::string& path, const std::vector<Dataset>& sets, double time = 0.0, long long step = 0);

/// The same file written by every rank of `comm` at once with MPI-IO (parallel HDF5): each rank passes
/// its own rows of every dataset (same names, columns and types on all ranks), which land after those of
/// the lower ranks; a rank may pass none. On one rank the file is the one write_hdf5 writes. Collective.
/// Needs an HDF5 built with MPI (Debian's libhdf5-openmpi-dev); otherwise it throws.
void write_hdf5_collective(const std::string& path, MPI_Comm comm, const std::vector<Dataset>& local_sets,
                           double time = 0.0, long long step = 0);

/// Reads a double (or integer, converted) dataset; rows and cols from its shape.
std::vector<double> read_hdf5_doubles(const std::string& path, const std::string& name, size_t* rows = nullptr,
                                      size_t* cols = nullptr);

/// The XDMF index of a particle snapshot series: a temporal collection of polyvertex grids.
class XdmfIndex {
 public:
  explicit XdmfIndex(std::string path) : path_(std::move(path)) {}
  /// Records a snapshot (file name relative to the index) and rewrites the index, so that an interrupted
  /// run still leaves an index that opens.
  void add(double time, const std::string& h5_file, size_t particles);

 private:
  struct Entry { double time; std::string file; size_t n; };
  std::string path_;
  std::vector<Entry> entries_;
  void write() const;
};

}  // namespace mpsflow::io
