#include "io/h5_util.hpp"

#include <algorithm>
#include <stdexcept>

namespace immerse::h5 {
namespace {

// The size of the file holding `obj` (0 if unknown). immerse writes data
// uncompressed, so a dataset or attribute that claims more bytes than its
// file is corrupt: checked before allocating what it claims.
hsize_t file_size(hid_t obj) {
  Handle f(H5Iget_file_id(obj), H5Fclose);
  hsize_t size = 0;
  if (!f.valid() || H5Fget_filesize(f, &size) < 0) return 0;
  return size;
}

// Datasets are contiguous, uncompressed and written in full (docs/format.md):
// one that claims more than its file holds or lacks its storage is corrupt,
// rejected before we allocate what it claims and before libhdf5 reads it
// (1.10.8 crashes reading some unallocated ones: docs/fuzzing.md).
void check_stored(hid_t ds, hsize_t n, std::size_t esize, const std::string& name) {
  if (n == 0) return;
  if (esize == 0 || n > file_size(ds) / esize || H5Dget_storage_size(ds) != n * esize)
    throw std::runtime_error("dataset " + name + ": not stored in full in the file");
}

}  // namespace

void check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(std::string("HDF5: ") + what + " failed");
}
hid_t check_id(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("HDF5: ") + what + " failed");
  return id;
}

Handle create_group(hid_t parent, const std::string& name) {
  return {check_id(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   "create group"),
          H5Gclose};
}
Handle open_group(hid_t parent, const std::string& name) {
  return {check_id(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), ("open group " + name).c_str()),
          H5Gclose};
}

void write_raw(hid_t parent, const std::string& name, hid_t type, const void* data,
               const std::vector<hsize_t>& dims, hid_t file_type) {
  Handle space(check_id(H5Screate_simple(int(dims.size()), dims.data(), nullptr), "dataspace"),
               H5Sclose);
  Handle ds(check_id(H5Dcreate2(parent, name.c_str(), file_type >= 0 ? file_type : type, space, H5P_DEFAULT, H5P_DEFAULT,
                                H5P_DEFAULT),
                     ("create dataset " + name).c_str()),
            H5Dclose);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n > 0) check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), ("write " + name).c_str());
}

void write_int64_slabs(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                       const std::function<void(hsize_t, hsize_t, std::int64_t*)>& fill) {
  Handle space(check_id(H5Screate_simple(int(dims.size()), dims.data(), nullptr), "dataspace"), H5Sclose);
  Handle ds(check_id(H5Dcreate2(parent, name.c_str(), H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                     ("create dataset " + name).c_str()),
            H5Dclose);
  const hsize_t n = dims[0];
  hsize_t per_row = 1;
  for (std::size_t d = 1; d < dims.size(); ++d) per_row *= dims[d];
  const hsize_t slab = std::max<hsize_t>(1, (hsize_t(1) << 18) / std::max<hsize_t>(1, per_row));  // about 2 MiB
  std::vector<std::int64_t> buf(std::size_t(std::min(n, slab) * per_row));
  for (hsize_t first = 0; first < n; first += slab) {
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = first;
    count[0] = std::min(slab, n - first);
    fill(first, count[0], buf.data());
    Handle mem(check_id(H5Screate_simple(int(count.size()), count.data(), nullptr), "dataspace"), H5Sclose);
    check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "select slab");
    check(H5Dwrite(ds, H5T_NATIVE_INT64, mem, space, H5P_DEFAULT, buf.data()), ("write " + name).c_str());
  }
}

void write_root_tags(hid_t parent, const std::string& name, const Mesh& m) {
  write_int64_slabs(parent, name, {hsize_t(m.num_cells())}, [&](hsize_t first, hsize_t count, std::int64_t* out) {
    for (hsize_t i = 0; i < count; ++i) out[i] = m.root_tag(Index(first + i));
  });
}

void attr_string(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type, std::max<std::size_t>(1, value.size())), "string size");
  check(H5Tset_strpad(type, H5T_STR_NULLPAD), "string pad");
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(check_id(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                    ("create attribute " + name).c_str()),
           H5Aclose);
  const std::string v = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(a, type, v.data()), "write attribute");
}

void attr_int64(hid_t obj, const std::string& name, const std::vector<std::int64_t>& v) {
  const hsize_t n = v.size();
  Handle space(v.size() == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a(check_id(H5Acreate2(obj, name.c_str(), H5T_NATIVE_INT64, space, H5P_DEFAULT,
                               H5P_DEFAULT),
                    ("create attribute " + name).c_str()),
           H5Aclose);
  check(H5Awrite(a, H5T_NATIVE_INT64, v.data()), "write attribute");
}

std::string read_attr_string(hid_t obj, const std::string& name) {
  Handle a(check_id(H5Aopen(obj, name.c_str(), H5P_DEFAULT), ("attribute " + name).c_str()),
           H5Aclose);
  Handle type(H5Aget_type(a), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING) throw std::runtime_error("attribute " + name + " is not a string");
  if (H5Tis_variable_str(type) > 0) throw std::runtime_error("attribute " + name + ": variable-length string");
  const std::size_t n = H5Tget_size(type);
  if (n > file_size(obj)) throw std::runtime_error("attribute " + name + ": larger than the file");
  std::string s(n, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem, n);
  H5Tset_strpad(mem, H5T_STR_NULLPAD);
  check(H5Aread(a, mem, s.data()), "read attribute");
  s.resize(std::find(s.begin(), s.end(), '\0') - s.begin());
  return s;
}

std::int64_t read_attr_int64(hid_t obj, const std::string& name) {
  Handle a(check_id(H5Aopen(obj, name.c_str(), H5P_DEFAULT), ("attribute " + name).c_str()),
           H5Aclose);
  Handle space(H5Aget_space(a), H5Sclose);
  if (H5Sget_simple_extent_npoints(space) != 1)
    throw std::runtime_error("attribute " + name + " is not a scalar");
  std::int64_t v = 0;
  check(H5Aread(a, H5T_NATIVE_INT64, &v), "read attribute");
  return v;
}

template <class T>
std::vector<T> read(hid_t parent, const std::string& name, std::vector<hsize_t>* dims) {
  Handle ds(check_id(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), ("dataset " + name).c_str()),
            H5Dclose);
  Handle space(H5Dget_space(ds), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0 || rank > 8) throw std::runtime_error("dataset " + name + ": bad rank");
  std::vector<hsize_t> d(rank);
  H5Sget_simple_extent_dims(space, d.data(), nullptr);
  hsize_t n = 1;
  for (hsize_t x : d) {
    if (x != 0 && n > (hsize_t(1) << 40) / x) throw std::runtime_error("dataset " + name + ": too large");
    n *= x;
  }
  Handle ftype(H5Dget_type(ds), H5Tclose);
  check_stored(ds, n, ftype.valid() ? H5Tget_size(ftype) : 0, name);
  std::vector<T> out(n);
  if (n > 0) check(H5Dread(ds, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                   ("read " + name).c_str());
  if (dims) *dims = d;
  return out;
}
template std::vector<double> read<double>(hid_t, const std::string&, std::vector<hsize_t>*);
template std::vector<std::int64_t> read<std::int64_t>(hid_t, const std::string&, std::vector<hsize_t>*);
template std::vector<std::int32_t> read<std::int32_t>(hid_t, const std::string&, std::vector<hsize_t>*);
template std::vector<std::int8_t> read<std::int8_t>(hid_t, const std::string&, std::vector<hsize_t>*);
template std::vector<std::uint8_t> read<std::uint8_t>(hid_t, const std::string&, std::vector<hsize_t>*);

void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& s) {
  std::size_t len = 1;
  for (const auto& x : s) len = std::max(len, x.size());
  std::vector<char> buf(len * s.size(), '\0');
  for (std::size_t i = 0; i < s.size(); ++i) std::copy(s[i].begin(), s[i].end(), buf.begin() + i * len);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, len);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  write_raw(parent, name, type, buf.data(), {hsize_t(s.size())});
}

std::vector<std::string> read_strings(hid_t parent, const std::string& name) {
  Handle ds(check_id(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), ("dataset " + name).c_str()),
            H5Dclose);
  Handle type(H5Dget_type(ds), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) > 0)
    throw std::runtime_error("dataset " + name + " is not fixed-length strings");
  Handle space(H5Dget_space(ds), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  const std::size_t len = H5Tget_size(type);
  if (n < 0 || len == 0) throw std::runtime_error("dataset " + name + ": bad size");
  check_stored(ds, hsize_t(n), len, name);
  std::vector<char> buf(std::size_t(n) * len);
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem, len);
  H5Tset_strpad(mem, H5T_STR_NULLPAD);
  if (n > 0) check(H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "read strings");
  std::vector<std::string> out;
  for (hssize_t i = 0; i < n; ++i) {
    const char* p = buf.data() + i * len;
    out.emplace_back(p, std::find(p, p + len, '\0'));
  }
  return out;
}

void write_interface_table(hid_t parent, const std::string& name, const InterfaceTable& t) {
  Handle g = create_group(parent, name);
  const hsize_t n = t.size();
  // The packed cell faces as (cell, face) pairs.
  auto pairs = [](const FillLater<RowFace>& v, hsize_t per_row) {
    return [&v, per_row](hsize_t first, hsize_t count, std::int64_t* out) {
      for (hsize_t i = first * per_row; i < (first + count) * per_row; ++i) {
        *out++ = cf_cell(v[i]);
        *out++ = cf_face(v[i]);
      }
    };
  };
  write_int64_slabs(g, "master", {n, 2}, pairs(t.master, 1));
  write_int64(g, "nodes", t.nodes, {n, hsize_t(t.nodes_per_row)});
  write_int64_slabs(g, "slaves", {n, hsize_t(t.slaves_per_row), 2}, pairs(t.slaves, hsize_t(t.slaves_per_row)));
}

void write_patches(hid_t parent, const std::string& tags, const std::string& names,
                   const std::vector<Patch>& patches) {
  std::vector<std::int32_t> tag;
  std::vector<std::string> name;
  for (const Patch& p : patches) {
    tag.push_back(p.tag);
    name.push_back(p.name);
  }
  write(parent, tags, tag);
  write_strings(parent, names, name);
}

}  // namespace immerse::h5
