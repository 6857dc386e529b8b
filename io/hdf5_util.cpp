#include "io/hdf5_util.hpp"

#include "io/guarded_read.hpp"
#include "io/hdf5_program.hpp"
#include "io/output_error.hpp"

#include <cmath>
#include <stdexcept>
#include <typeinfo>

namespace impulse::h5 {
namespace {

struct StackMessages {
  std::string top;     ///< the first (outermost) message
  std::string system;  ///< "error message = '...'" of the file driver, if any
};

herr_t collect_message(unsigned n, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<StackMessages*>(data);
  if (!err->desc) return 0;
  const std::string desc = err->desc;
  if (n == 0) out->top = desc;
  // H5FDsec2.c: "file write failed: ..., errno = 28, error message = 'No space left on device', ..."
  const std::string key = "error message = '";
  const size_t at = desc.find(key);
  if (at != std::string::npos && out->system.empty()) {
    const size_t end = desc.find('\'', at + key.size());
    out->system = desc.substr(at + key.size(), end == std::string::npos ? std::string::npos : end - at - key.size());
  }
  return 0;
}

}  // namespace

std::string last_error() {
  StackMessages msg;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_message, &msg);
  if (!msg.system.empty()) return msg.system;
  return msg.top.empty() ? "HDF5 error" : msg.top;
}

void configure_library() {
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw std::runtime_error(what + ": " + last_error());
  return id;
}

void write_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  H5Tset_cset(type, H5T_CSET_UTF8);
  Handle space(check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle attr(check(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                    "create attribute " + name),
              H5Aclose);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(attr, type, padded.data()), "write attribute " + name);
}

namespace {
/// A scalar attribute stored as `file_type`, written from `memory_type`.
void write_scalar_attribute(hid_t object, const std::string& name, hid_t file_type, hid_t memory_type,
                            const void* value) {
  Handle space(check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle attr(check(H5Acreate2(object, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                    "create attribute " + name),
              H5Aclose);
  check(H5Awrite(attr, memory_type, value), "write attribute " + name);
}
}  // namespace

void write_double_attribute(hid_t object, const std::string& name, double value) {
  write_scalar_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void write_int_attribute(hid_t object, const std::string& name, long value) {
  write_scalar_attribute(object, name, H5T_STD_I64LE, H5T_NATIVE_LONG, &value);
}

bool has_attribute(hid_t object, const std::string& name) {
  return H5Aexists(object, name.c_str()) > 0;
}

std::string read_string_attribute(hid_t object, const std::string& name) {
  Handle attr(check(H5Aopen(object, name.c_str(), H5P_DEFAULT), "open attribute " + name),
              H5Aclose);
  Handle type(check(H5Aget_type(attr), "attribute type"), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING)
    throw std::runtime_error("attribute " + name + " is not a string");
  if (H5Tis_variable_str(type) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));  // h5py writes UTF-8
    char* s = nullptr;
    check(H5Aread(attr, mem, &s), "read attribute " + name);
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const size_t n = H5Tget_size(type);
  std::string out(n, '\0');
  check(H5Aread(attr, type, out.data()), "read attribute " + name);
  const auto end = out.find('\0');
  if (end != std::string::npos) out.resize(end);
  return out;
}

namespace {
template <typename T>
T read_scalar_attribute(hid_t object, const std::string& name, hid_t memory_type) {
  Handle attr(check(H5Aopen(object, name.c_str(), H5P_DEFAULT), "open attribute " + name),
              H5Aclose);
  T v = 0;
  check(H5Aread(attr, memory_type, &v), "read attribute " + name);
  return v;
}
}  // namespace

double read_double_attribute(hid_t object, const std::string& name) {
  return read_scalar_attribute<double>(object, name, H5T_NATIVE_DOUBLE);
}

long read_int_attribute(hid_t object, const std::string& name) {
  return read_scalar_attribute<long>(object, name, H5T_NATIVE_LONG);
}

std::vector<std::string> attribute_names(hid_t object) {
  std::vector<std::string> names;
  H5O_info_t info;
  if (H5Oget_info2(object, &info, H5O_INFO_NUM_ATTRS) < 0) return names;
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    char buf[256];
    const ssize_t n = H5Aget_name_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf,
                                         sizeof(buf), H5P_DEFAULT);
    if (n > 0) names.emplace_back(buf, std::min<size_t>(n, sizeof(buf) - 1));
  }
  return names;
}

void write_dataset(hid_t parent, const std::string& name, hid_t type,
                   const std::vector<hsize_t>& dims, const void* data) {
  Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                     "dataspace for " + name),
               H5Sclose);
  Handle set(check(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT),
                   "create dataset " + name),
             H5Dclose);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total > 0) {
    const hid_t mem = H5Tget_class(type) == H5T_FLOAT ? H5T_NATIVE_DOUBLE
                      : H5Tget_size(type) == 8       ? H5T_NATIVE_LONG
                                                     : H5T_NATIVE_INT;
    check(H5Dwrite(set, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name);
  }
}

std::vector<hsize_t> dataset_dims(hid_t parent, const std::string& name) {
  Handle set(check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose);
  Handle space(check(H5Dget_space(set), "dataspace of " + name), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(std::max(rank, 0));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

namespace {
template <typename T>
void read_all(hid_t parent, const std::string& name, hid_t mem, std::vector<T>* out,
              std::vector<hsize_t>* dims_out) {
  Handle set(check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose);
  Handle space(check(H5Dget_space(set), "dataspace of " + name), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) throw std::runtime_error(name + ": unreadable dataspace");
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  // A corrupt header can claim any size: refuse more elements than the file
  // could hold (impulse writes no compressed data; the margin covers a last
  // chunk that an interrupted writer had extended but not yet written).
  Handle type(check(H5Dget_type(set), "type of " + name), H5Tclose);
  const double element_bytes = double(std::max<size_t>(1, H5Tget_size(type)));
  hsize_t file_bytes = 0;
  {
    Handle file(check(H5Iget_file_id(set), "file of " + name), H5Fclose);
    H5Fget_filesize(file, &file_bytes);
  }
  double total_d = 1.0;
  for (hsize_t d : dims) total_d *= double(d);
  if (total_d * element_bytes > 2.0 * double(file_bytes) + double(1 << 20))
    throw std::runtime_error(name + ": claims " + std::to_string(total_d) + " elements, more than the " +
                             std::to_string(file_bytes) + "-byte file can hold (the file is corrupt)");
  const hsize_t total = hsize_t(total_d);
  out->resize(total);
  if (total > 0) check(H5Dread(set, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()), "read " + name);
  if (dims_out) *dims_out = dims;
}
}  // namespace

void read_doubles(hid_t parent, const std::string& name, std::vector<double>* out,
                  std::vector<hsize_t>* dims) {
  read_all(parent, name, H5T_NATIVE_DOUBLE, out, dims);
}

void read_ints(hid_t parent, const std::string& name, std::vector<long>* out,
               std::vector<hsize_t>* dims) {
  read_all(parent, name, H5T_NATIVE_LONG, out, dims);
}

bool exists(hid_t parent, const std::string& path) {
  // Check each component so that a missing intermediate group is not an error.
  size_t pos = 0;
  while (true) {
    const size_t next = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, next);
    if (!prefix.empty() && prefix != "/" && H5Lexists(parent, prefix.c_str(), H5P_DEFAULT) <= 0)
      return false;
    if (next == std::string::npos) return true;
    pos = next;
  }
}

std::vector<std::string> children(hid_t group) {
  std::vector<std::string> names;
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) return names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[512];
    const ssize_t n = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf,
                                         sizeof(buf), H5P_DEFAULT);
    if (n > 0) names.emplace_back(buf, std::min<size_t>(n, sizeof(buf) - 1));
  }
  return names;
}

namespace {
/// h5::check's errors are exactly std::runtime_error; derived types are other components'.
bool is_hdf5_failure(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const OutputError&) {
    return false;
  } catch (const std::runtime_error& r) {
    return typeid(r) == typeid(std::runtime_error);
  } catch (...) {
    return false;
  }
}
}  // namespace

void write_file_atomically(const std::filesystem::path& out, const std::string& what,
                           const std::function<void(hid_t)>& fill) {
  QuietErrors quiet;
  const std::filesystem::path tmp = out.string() + ".tmp";
  hid_t file = -1;
  try {
    file = check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create " + tmp.string());
    fill(file);
    check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush");
    const hid_t closing = file;
    file = -1;
    check(H5Fclose(closing), "close");
  } catch (...) {
    const std::exception_ptr e = std::current_exception();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);  // `file`, if still open, is left unclosed (Handle::release)
    if (!is_hdf5_failure(e)) std::rethrow_exception(e);
    try {
      std::rethrow_exception(e);
    } catch (const std::runtime_error& r) {
      throw OutputError(out, what, r.what());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw OutputError(out, what, "renaming " + tmp.string() + ": " + ec.message());
  }
  remember_known_good(out);  // written by this process: read once (io/guarded_read.hpp)
}

void require_finite(const std::vector<double>& values, const std::string& name, size_t row_size) {
  for (size_t k = 0; k < values.size(); ++k)
    if (!std::isfinite(values[k]))
      throw std::runtime_error(name + ": non-finite value at row " + std::to_string(k / row_size));
}

void require_vertex_indices(const std::vector<long>& indices, const std::string& name, long vertices) {
  for (long i : indices)
    if (i < 0 || i >= vertices)
      throw std::runtime_error(name + " refers to vertex " + std::to_string(i) + ", outside [0, " +
                               std::to_string(vertices) + ")");
}

}  // namespace impulse::h5

namespace impulse {
void configure_hdf5_for_program() { h5::configure_library(); }
}  // namespace impulse
