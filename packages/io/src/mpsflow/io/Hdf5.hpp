#pragma once
/// \file Hdf5.hpp
/// \brief HDF5 files that ParaView (through XDMF) and Python (h5py) open: particle snapshots, time series.
#include <mpi.h>

#include <string>
#include <utility>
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

/// Scalar attributes on a file's root beside "time" and "step" (a checkpoint's state).
struct Attributes {
  std::vector<std::pair<std::string, double>> reals;
  std::vector<std::pair<std::string, long long>> ints;
  std::vector<std::pair<std::string, std::string>> strings;
};

/// Writes datasets into a new file (replacing it), with scalar attributes "time" and "step" on the root.
void write_hdf5(const std::string& path, const std::vector<Dataset>& sets, double time = 0.0, long long step = 0);

/// The same file written by every rank of `comm` at once with MPI-IO (parallel HDF5): each rank passes
/// its own rows of every dataset (same names, columns and types on all ranks), which land after those of
/// the lower ranks; a rank may pass none. On one rank the file is the one write_hdf5 writes. Collective.
/// Needs an HDF5 built with MPI (Debian's libhdf5-openmpi-dev); otherwise it throws.
void write_hdf5_collective(const std::string& path, MPI_Comm comm, const std::vector<Dataset>& local_sets,
                           double time = 0.0, long long step = 0, const Attributes& attributes = {});

/// Rows [first, first + count) of a dataset (all rows when count is npos), doubles or integers converted;
/// the dataset's columns in *cols. Throws naming the file and the dataset.
std::vector<double> read_hdf5_rows(const std::string& path, const std::string& name, size_t first = 0,
                                   size_t count = size_t(-1), size_t* cols = nullptr);
std::vector<long long> read_hdf5_int_rows(const std::string& path, const std::string& name, size_t first = 0,
                                          size_t count = size_t(-1));
/// The rows of a dataset, 0 when the file has no such dataset.
size_t hdf5_rows(const std::string& path, const std::string& name);

/// A root attribute written by write_hdf5* (time, step or one of Attributes); throws when it is missing.
double read_hdf5_real_attribute(const std::string& path, const std::string& name);
long long read_hdf5_int_attribute(const std::string& path, const std::string& name);
std::string read_hdf5_string_attribute(const std::string& path, const std::string& name);

/// Reads a double (or integer, converted) dataset; rows and cols from its shape.
std::vector<double> read_hdf5_doubles(const std::string& path, const std::string& name, size_t* rows = nullptr,
                                      size_t* cols = nullptr);

/// The XDMF index of a particle snapshot series: a temporal collection of polyvertex grids.
class XdmfIndex {
 public:
  explicit XdmfIndex(std::string path) : path_(std::move(path)) {}
  /// The snapshots a restarted run already has: the index continues from them.
  void restore(const std::vector<double>& times, const std::vector<std::string>& files,
               const std::vector<size_t>& particles);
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
