#include "mpsflow/io/Hdf5.hpp"

#include <hdf5.h>
#include <sys/resource.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <iomanip>
#include <stdexcept>

namespace mpsflow::io {

namespace {
void check(herr_t status, const std::string& what, const std::string& path) {
  if (status < 0) throw std::runtime_error("HDF5: " + what + " failed for " + path + " (disk full or file size limit?)");
}
/// An HDF5 identifier closed when it goes out of scope, on every path out: a failed write leaves no open
/// file for the library to flush at exit (after MPI is gone).
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { release(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id_; }
  herr_t release() {
    const herr_t s = id_ >= 0 ? close_(id_) : 0;
    id_ = -1;
    return s;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Bytes a file of these datasets and attributes takes at most (data plus HDF5's headers, generously).
double file_bytes(const std::vector<size_t>& values, const Attributes& a) {
  double b = 64.0 * 1024;
  for (size_t v : values) b += 8.0 * v + 4096.0;
  for (const auto& [name, v] : a.strings) b += double(v.size()) + 1024.0;
  return b;
}

/// Refuses a write that cannot fit, before HDF5 starts it: HDF5 does not recover from a write that fails
/// half way (the file stays open and the library crashes at exit), so a full disk or a file size limit
/// (ulimit -f) is found here, with a message that says which.
std::string room_problem(const std::string& path, double bytes) {
  std::ostringstream os;
  os.precision(3);
  rlimit lim{};
  if (getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && bytes > double(lim.rlim_cur)) {
    os << "cannot write " << path << ": it needs about " << bytes / 1e6 << " MB, above the file size limit of "
       << double(lim.rlim_cur) / 1e6 << " MB (ulimit -f)";
    return os.str();
  }
  const std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/') + 1);
  struct statvfs fs{};
  if (statvfs(dir.c_str(), &fs) == 0 && double(fs.f_bavail) * double(fs.f_frsize) < bytes) {
    os << "cannot write " << path << ": it needs about " << bytes / 1e6 << " MB and the disk has "
       << double(fs.f_bavail) * double(fs.f_frsize) / 1e6 << " MB free";
    return os.str();
  }
  return "";
}

/// Failures are reported by the exceptions below, in one line, not by HDF5's error stack on stderr.
void quiet_hdf5_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
void write_scalar_attribute(hid_t obj, const char* name, hid_t type, const void* value, const std::string& path) {
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) throw std::runtime_error(std::string("HDF5: cannot create attribute ") + name + " in " + path);
  check(H5Awrite(attr, type, value), "attribute write", path);
  H5Aclose(attr);
  H5Sclose(space);
}
void write_attributes(hid_t file, const Attributes& a, const std::string& path) {
  for (const auto& [name, v] : a.reals) write_scalar_attribute(file, name.c_str(), H5T_NATIVE_DOUBLE, &v, path);
  for (const auto& [name, v] : a.ints) write_scalar_attribute(file, name.c_str(), H5T_NATIVE_LLONG, &v, path);
  for (const auto& [name, v] : a.strings) {
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, v.size() + 1);
    write_scalar_attribute(file, name.c_str(), type, v.c_str(), path);
    H5Tclose(type);
  }
}

/// H5Fopen without HDF5's own error stack on stderr (the caller says what went wrong, in one line).
hid_t open_quietly(const std::string& p) {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &func, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t id = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  H5Eset_auto2(H5E_DEFAULT, func, data);
  return id;
}

/// A file opened read-only and closed on every path out.
struct ReadFile {
  hid_t id;
  std::string path;
  explicit ReadFile(const std::string& p) : id(open_quietly(p)), path(p) {
    if (id < 0) throw std::runtime_error("HDF5: cannot open " + p + " (missing, truncated or not an HDF5 file)");
  }
  ~ReadFile() { H5Fclose(id); }
  hid_t attribute(const std::string& name) const {
    if (H5Aexists(id, name.c_str()) <= 0) throw std::runtime_error("HDF5: " + path + " has no attribute " + name);
    return H5Aopen(id, name.c_str(), H5P_DEFAULT);
  }
};

template <class T>
std::vector<T> read_rows(const std::string& path, const std::string& name, size_t first, size_t count, size_t* cols,
                         hid_t mem_type) {
  ReadFile f(path);
  if (H5Lexists(f.id, name.c_str(), H5P_DEFAULT) <= 0) throw std::runtime_error("HDF5: no dataset " + name + " in " + path);
  hid_t set = H5Dopen2(f.id, name.c_str(), H5P_DEFAULT);
  hid_t space = H5Dget_space(set);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_ndims(space);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  const size_t rows = dims[0], c = rank > 1 ? dims[1] : 1;
  if (count == size_t(-1)) count = first <= rows ? rows - first : 0;
  if (first + count > rows) {
    H5Sclose(space);
    H5Dclose(set);
    throw std::runtime_error("HDF5: " + path + ": dataset " + name + " has " + std::to_string(rows) + " rows, not " +
                             std::to_string(first + count));
  }
  std::vector<T> out(count * c);
  if (!out.empty()) {
    hsize_t start[2] = {first, 0}, n[2] = {count, c};
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, n, nullptr);
    hid_t mspace = H5Screate_simple(rank, n, nullptr);
    const herr_t st = H5Dread(set, mem_type, mspace, space, H5P_DEFAULT, out.data());
    H5Sclose(mspace);
    if (st < 0) {
      H5Sclose(space);
      H5Dclose(set);
      throw std::runtime_error("HDF5: read of " + name + " failed for " + path);
    }
  }
  H5Sclose(space);
  H5Dclose(set);
  if (cols) *cols = c;
  return out;
}
}  // namespace

std::vector<double> read_hdf5_rows(const std::string& path, const std::string& name, size_t first, size_t count,
                                   size_t* cols) {
  return read_rows<double>(path, name, first, count, cols, H5T_NATIVE_DOUBLE);
}

std::vector<long long> read_hdf5_int_rows(const std::string& path, const std::string& name, size_t first,
                                          size_t count) {
  return read_rows<long long>(path, name, first, count, nullptr, H5T_NATIVE_LLONG);
}

size_t hdf5_rows(const std::string& path, const std::string& name) {
  ReadFile f(path);
  if (H5Lexists(f.id, name.c_str(), H5P_DEFAULT) <= 0) return 0;
  hid_t set = H5Dopen2(f.id, name.c_str(), H5P_DEFAULT);
  hid_t space = H5Dget_space(set);
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  H5Sclose(space);
  H5Dclose(set);
  return dims[0];
}

double read_hdf5_real_attribute(const std::string& path, const std::string& name) {
  ReadFile f(path);
  hid_t a = f.attribute(name);
  double v = 0.0;
  const herr_t st = H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  check(st, "read of attribute " + name, path);
  return v;
}

long long read_hdf5_int_attribute(const std::string& path, const std::string& name) {
  ReadFile f(path);
  hid_t a = f.attribute(name);
  long long v = 0;
  const herr_t st = H5Aread(a, H5T_NATIVE_LLONG, &v);
  H5Aclose(a);
  check(st, "read of attribute " + name, path);
  return v;
}

std::string read_hdf5_string_attribute(const std::string& path, const std::string& name) {
  ReadFile f(path);
  hid_t a = f.attribute(name);
  hid_t type = H5Aget_type(a);
  const size_t size = H5Tget_size(type);
  std::string v(size, '\0');
  const herr_t st = H5Aread(a, type, v.data());
  H5Tclose(type);
  H5Aclose(a);
  check(st, "read of attribute " + name, path);
  v.resize(std::strlen(v.c_str()));
  return v;
}

namespace {
void write_serial(const std::string& path, const std::vector<Dataset>& sets, double time, long long step,
                  const Attributes& attributes);
}

void write_hdf5(const std::string& path, const std::vector<Dataset>& sets, double time, long long step) {
  write_serial(path, sets, time, step, {});
}

namespace {
void write_serial(const std::string& path, const std::vector<Dataset>& sets, double time, long long step,
                  const Attributes& attributes) {
  std::vector<size_t> values;
  for (const auto& d : sets) values.push_back(d.rows * d.cols);
  const std::string room = room_problem(path, file_bytes(values, attributes));
  if (!room.empty()) throw std::runtime_error(room);
  quiet_hdf5_errors();
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (file < 0) throw std::runtime_error("HDF5: cannot create " + path + " (is the directory there and writable?)");
  write_scalar_attribute(file, "time", H5T_NATIVE_DOUBLE, &time, path);
  write_scalar_attribute(file, "step", H5T_NATIVE_LLONG, &step, path);
  write_attributes(file, attributes, path);
  for (const auto& d : sets) {
    const int rank = d.cols == 1 ? 1 : 2;
    hsize_t dims[2] = {d.rows, d.cols};
    Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
    const bool is_int = !d.ints.empty() || d.doubles.empty();
    hid_t type = is_int ? H5T_NATIVE_LLONG : H5T_NATIVE_DOUBLE;
    Handle set(H5Dcreate2(file, d.name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    if (set < 0) throw std::runtime_error("HDF5: cannot create dataset " + d.name + " in " + path);
    const size_t expected = d.rows * d.cols;
    if ((is_int ? d.ints.size() : d.doubles.size()) != expected)
      throw std::logic_error("HDF5: dataset " + d.name + " has the wrong number of values");
    if (expected > 0)
      check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                     is_int ? static_cast<const void*>(d.ints.data()) : static_cast<const void*>(d.doubles.data())),
            "write of " + d.name, path);
  }
  check(file.release(), "close", path);
}
}  // namespace

void write_hdf5_collective(const std::string& path, MPI_Comm comm, const std::vector<Dataset>& local_sets,
                           double time, long long step, const Attributes& attributes) {
#ifndef H5_HAVE_PARALLEL
  (void)attributes;
  (void)comm;
  (void)local_sets;
  (void)time;
  (void)step;
  throw std::runtime_error("HDF5: " + path + ": this HDF5 has no MPI-IO (install libhdf5-openmpi-dev and rebuild)");
#else
  int nranks = 1;
  MPI_Comm_size(comm, &nranks);
  if (nranks == 1) {  // the same file through the POSIX driver: a failed write there closes cleanly
    write_serial(path, local_sets, time, step, attributes);
    return;
  }
  // Sizes first (collective), so that every rank knows every dataset's shape and its own offset in it.
  const size_t ns = local_sets.size();
  std::vector<unsigned long long> local_rows(ns), total(ns), offset(ns, 0);
  for (size_t k = 0; k < ns; ++k) {
    const Dataset& d = local_sets[k];
    const bool is_int = !d.ints.empty() || d.doubles.empty();
    if ((is_int ? d.ints.size() : d.doubles.size()) != d.rows * d.cols)
      throw std::logic_error("HDF5: dataset " + d.name + " has the wrong number of values");
    local_rows[k] = d.rows;
  }
  MPI_Allreduce(local_rows.data(), total.data(), int(ns), MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm);
  MPI_Exscan(local_rows.data(), offset.data(), int(ns), MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm);
  int me = 0;
  MPI_Comm_rank(comm, &me);
  if (me == 0) std::fill(offset.begin(), offset.end(), 0ull);
  // A dataset that holds integers on some rank holds integers on all: a rank with no rows cannot tell.
  std::vector<int> local_int(ns), any_int(ns);
  for (size_t k = 0; k < ns; ++k) local_int[k] = !local_sets[k].ints.empty();
  MPI_Allreduce(local_int.data(), any_int.data(), int(ns), MPI_INT, MPI_MAX, comm);

  {  // rank 0 judges the room for the whole file; every rank stops together when there is none
    std::vector<size_t> values;
    for (size_t k = 0; k < ns; ++k) values.push_back(size_t(total[k]) * local_sets[k].cols);
    std::string room = me == 0 ? room_problem(path, file_bytes(values, attributes)) : std::string();
    int bad = !room.empty();
    MPI_Bcast(&bad, 1, MPI_INT, 0, comm);
    if (bad) throw std::runtime_error(me == 0 ? room : "cannot write " + path + " (rank 0 found no room for it)");
  }
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL);
  quiet_hdf5_errors();
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
  H5Pclose(fapl);
  if (file < 0) throw std::runtime_error("HDF5: cannot create " + path + " (is the directory there and writable?)");
  write_scalar_attribute(file, "time", H5T_NATIVE_DOUBLE, &time, path);
  write_scalar_attribute(file, "step", H5T_NATIVE_LLONG, &step, path);
  write_attributes(file, attributes, path);
  Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE);
  for (size_t k = 0; k < ns; ++k) {
    const Dataset& d = local_sets[k];
    const int rank = d.cols == 1 ? 1 : 2;
    hsize_t dims[2] = {total[k], d.cols};
    Handle fspace(H5Screate_simple(rank, dims, nullptr), H5Sclose);
    const bool is_int = any_int[k] != 0 || (d.doubles.empty() && total[k] == 0);
    hid_t type = is_int ? H5T_NATIVE_LLONG : H5T_NATIVE_DOUBLE;
    Handle set(H5Dcreate2(file, d.name.c_str(), type, fspace, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    if (set < 0) throw std::runtime_error("HDF5: cannot create dataset " + d.name + " in " + path);
    hsize_t start[2] = {offset[k], 0}, count[2] = {d.rows, d.cols};
    hsize_t mdims[2] = {d.rows > 0 ? d.rows : 1, d.cols};
    Handle mspace(H5Screate_simple(rank, mdims, nullptr), H5Sclose);
    if (d.rows > 0) {
      H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
    } else {
      H5Sselect_none(fspace);
      H5Sselect_none(mspace);
    }
    const void* data = d.rows == 0 ? nullptr
                       : is_int    ? static_cast<const void*>(d.ints.data())
                                   : static_cast<const void*>(d.doubles.data());
    if (total[k] > 0) check(H5Dwrite(set, type, mspace, fspace, dxpl, data), "collective write of " + d.name, path);
  }
  dxpl.release();
  check(file.release(), "close", path);
#endif
}

std::vector<double> read_hdf5_doubles(const std::string& path, const std::string& name, size_t* rows, size_t* cols) {
  size_t c = 1;
  std::vector<double> out = read_hdf5_rows(path, name, 0, size_t(-1), &c);
  if (rows) *rows = c ? out.size() / c : 0;
  if (cols) *cols = c;
  return out;
}

void XdmfIndex::restore(const std::vector<double>& times, const std::vector<std::string>& files,
                        const std::vector<size_t>& particles) {
  entries_.clear();
  for (size_t k = 0; k < times.size(); ++k) entries_.push_back({times[k], files[k], particles[k]});
  write();
}

void XdmfIndex::add(double time, const std::string& h5_file, size_t particles) {
  entries_.push_back({time, h5_file, particles});
  write();
}

void XdmfIndex::write() const {
  const std::string tmp = path_ + ".tmp";
  {
    std::ofstream os(tmp);
    os << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
       << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    os << std::setprecision(10);
    for (const auto& e : entries_) {
      auto item = [&](const std::string& name, const std::string& type, int prec, int cols) {
        std::ostringstream s;
        s << "     <DataItem Dimensions=\"" << e.n << (cols > 1 ? " " + std::to_string(cols) : "")
          << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << e.file << ":/"
          << name << "</DataItem>\n";
        return s.str();
      };
      os << "   <Grid Name=\"step\" GridType=\"Uniform\">\n    <Time Value=\"" << e.time << "\"/>\n"
         << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << e.n << "\"/>\n"
         << "    <Geometry GeometryType=\"XYZ\">\n" << item("position", "Float", 8, 3)
         << "    </Geometry>\n";
      const struct { const char* name; const char* center; const char* type; const char* nt; int cols; } attrs[] = {
          {"velocity", "Node", "Vector", "Float", 3}, {"pressure", "Node", "Scalar", "Float", 1},
          {"number_density", "Node", "Scalar", "Float", 1}, {"kind", "Node", "Scalar", "Int", 1},
          {"id", "Node", "Scalar", "Int", 1}};
      for (const auto& a : attrs) {
        // Positions and velocities are stored with 3 columns in 2D too (z = 0): XDMF vectors have 3.
        const int cols = std::string(a.type) == "Vector" ? 3 : 1;
        os << "    <Attribute Name=\"" << a.name << "\" AttributeType=\"" << a.type << "\" Center=\"" << a.center
           << "\">\n" << item(a.name, a.nt, 8, cols) << "    </Attribute>\n";
      }
      os << "   </Grid>\n";
    }
    os << "  </Grid>\n </Domain>\n</Xdmf>\n";
    os.flush();
    if (!os) throw std::runtime_error("cannot write " + tmp + " (disk full, file size limit, or the directory is gone?)");
  }
  if (std::rename(tmp.c_str(), path_.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + " to " + path_);
}

}  // namespace mpsflow::io
