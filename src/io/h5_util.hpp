// Thin RAII and typed helpers over the HDF5 C API, shared by the writers and
// readers. HDF5's own error printing is switched off: failures become
// exceptions that name the file.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh/mesh.hpp"
#include "refine/interfaces.hpp"

namespace immerse::h5 {

class Handle {
public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(close_, o.close_);
    return *this;
  }
  ~Handle() {
    if (id_ >= 0 && close_) close_(id_);
  }
  // Closes now and reports failure (a destructor cannot).
  herr_t close() {
    const herr_t r = id_ >= 0 && close_ ? close_(id_) : 0;
    id_ = -1;
    return r;
  }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }

private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

template <class T> hid_t native_type();
template <> inline hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> inline hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> inline hid_t native_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> inline hid_t native_type<std::uint32_t>() { return H5T_NATIVE_UINT32; }
template <> inline hid_t native_type<std::int8_t>() { return H5T_NATIVE_INT8; }
template <> inline hid_t native_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }

// Throws std::runtime_error with `what` when an HDF5 call failed.
void check(herr_t status, const char* what);
hid_t check_id(hid_t id, const char* what);

Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);

// `file_type` (default: `type`) is what the file stores; HDF5 converts.
void write_raw(hid_t parent, const std::string& name, hid_t type, const void* data,
               const std::vector<hsize_t>& dims, hid_t file_type = -1);
template <class T>
void write(hid_t parent, const std::string& name, std::span<const T> data, std::vector<hsize_t> dims = {}) {
  if (dims.empty()) dims = {hsize_t(data.size())};
  write_raw(parent, name, native_type<T>(), data.data(), dims);
}
template <class T, class A>
void write(hid_t parent, const std::string& name, const std::vector<T, A>& data, std::vector<hsize_t> dims = {}) {
  write(parent, name, std::span<const T>(data), std::move(dims));
}

// Node ids and offsets are 32-bit in memory and int64 in the formats
// (docs/format.md).
template <class T>
void write_int64(hid_t parent, const std::string& name, std::span<const T> data, std::vector<hsize_t> dims = {}) {
  if (dims.empty()) dims = {hsize_t(data.size())};
  write_raw(parent, name, native_type<T>(), data.data(), dims, H5T_NATIVE_INT64);
}
template <class T, class A>
void write_int64(hid_t parent, const std::string& name, const std::vector<T, A>& data, std::vector<hsize_t> dims = {}) {
  write_int64(parent, name, std::span<const T>(data), std::move(dims));
}

// An int64 dataset that the caller makes a slab of rows at a time: for data
// the program holds in another form (each cell's input element tag, the
// interface rows' packed cell faces), with no array of all of it.
// With dims {n, ...}: fill(first, count, out) makes rows first ..
// first+count-1, each of the product of the other dims.
void write_int64_slabs(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                       const std::function<void(hsize_t, hsize_t, std::int64_t*)>& fill);

// The element tags of the cells' input cells (docs/format.md: root).
void write_root_tags(hid_t parent, const std::string& name, const Mesh& m);

// Attributes: fixed-length ASCII strings (what VTKHDF readers expect) and
// int64 scalars or arrays.
void attr_string(hid_t obj, const std::string& name, const std::string& value);
void attr_int64(hid_t obj, const std::string& name, const std::vector<std::int64_t>& v);
std::string read_attr_string(hid_t obj, const std::string& name);
std::int64_t read_attr_int64(hid_t obj, const std::string& name);

// Reads a whole dataset as T (HDF5 converts integer widths). Throws when the
// dataset is missing; `dims` receives its shape.
template <class T>
std::vector<T> read(hid_t parent, const std::string& name, std::vector<hsize_t>* dims = nullptr);
std::vector<std::string> read_strings(hid_t parent, const std::string& name);

// An interface table as a group of master [n,2], nodes [n,K], slaves
// [n,S,2] (the native layout, shared by the FSDM extras).
void write_interface_table(hid_t parent, const std::string& name, const InterfaceTable& t);

// The patches as two datasets: tags (int32) and names (strings).
void write_patches(hid_t parent, const std::string& tags, const std::string& names,
                   const std::vector<Patch>& patches);
void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& s);

// Creates an HDF5 file at `temp`, runs `fill(file)`, closes it; failures
// become std::runtime_error. (The crash-safe rename is the caller's.)
template <class Fill>
void write_file(const std::string& temp, Fill&& fill) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle file(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) throw std::runtime_error("cannot create HDF5 file");
  fill(hid_t(file));
  check(file.close(), "close");
}

}  // namespace immerse::h5
