#pragma once
// Small RAII and helper layer over the HDF5 C API, shared by the trajectory,
// dataset and weights files.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <hdf5.h>

namespace impulse::h5 {

/// Owns an HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = -1;
  }
  /// Forgets the identifier without closing it. After a failed write HDF5's
  /// caches hold data it can no longer put in the file; closing would retry
  /// those writes (1.10.8 then loops or crashes, and may overwrite a consistent
  /// file with a broken superblock). A released file is left as it was after
  /// its last successful flush. Needs configure_library()'s H5dont_atexit.
  void release() { id_ = -1; }

 private:
  hid_t id_ = -1;
  herr_t (*closer_)(hid_t) = nullptr;
};

/// Silences HDF5's automatic error printing for the life of the object.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// Throws std::runtime_error("<what>: <HDF5 message>") when id < 0.
hid_t check(hid_t id, const std::string& what);

/// The system's reason for the failure on HDF5's error stack (the errno text its
/// file driver records, e.g. "File too large"), else HDF5's own top message.
std::string last_error();

/// For a program (not a library user): HDF5's automatic error printing off for
/// good (its messages are folded into impulse's), and no HDF5 clean-up at exit,
/// which would retry the writes of a file released after an output fault.
/// Call before any other HDF5 call.
void configure_library();

void write_string_attribute(hid_t object, const std::string& name, const std::string& value);
void write_double_attribute(hid_t object, const std::string& name, double value);
void write_int_attribute(hid_t object, const std::string& name, long value);
bool has_attribute(hid_t object, const std::string& name);
std::string read_string_attribute(hid_t object, const std::string& name);
double read_double_attribute(hid_t object, const std::string& name);
long read_int_attribute(hid_t object, const std::string& name);
std::vector<std::string> attribute_names(hid_t object);

/// Writes a fixed-size dataset of `dims` (row-major data).
void write_dataset(hid_t parent, const std::string& name, hid_t type,
                   const std::vector<hsize_t>& dims, const void* data);
/// Reads a dataset's dimensions.
std::vector<hsize_t> dataset_dims(hid_t parent, const std::string& name);
/// Reads a whole dataset into `out` (resized to the product of its dims).
void read_doubles(hid_t parent, const std::string& name, std::vector<double>* out,
                  std::vector<hsize_t>* dims = nullptr);
void read_ints(hid_t parent, const std::string& name, std::vector<long>* out,
               std::vector<hsize_t>* dims = nullptr);
bool exists(hid_t parent, const std::string& path);
/// Throws std::runtime_error "NAME: non-finite value at row R" for the first NaN
/// or infinity in `values`, read as rows of `row_size` numbers.
void require_finite(const std::vector<double>& values, const std::string& name, size_t row_size = 1);
/// Throws std::runtime_error "NAME refers to vertex I, outside [0, V)" for the
/// first element index outside the mesh.
void require_vertex_indices(const std::vector<long>& indices, const std::string& name, long vertices);
std::vector<std::string> children(hid_t group);

/// Creates `out` by `fill`ing a new HDF5 file at OUT.tmp, flushing and closing
/// it (each checked), then renaming it to `out`: `out` is either complete or
/// absent. If any of that fails, OUT.tmp is removed (its HDF5 handle released,
/// not closed: Handle::release) and the error is rethrown; failures of HDF5
/// calls (h5::check's std::runtime_error) become OutputError(out, what, reason).
/// Exceptions of other types thrown by `fill` (a reader's, say) pass unchanged.
void write_file_atomically(const std::filesystem::path& out, const std::string& what,
                           const std::function<void(hid_t)>& fill);

}  // namespace impulse::h5
