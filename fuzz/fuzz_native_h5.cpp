// Fuzz target: the native-HDF5 reader behind `immerse info`. Only
// InputError may come out, whatever the bytes; crashes inside libhdf5 itself
// are noted in docs/fuzzing.md rather than worked around here.
#include <hdf5.h>

#include <cstdio>
#include <cstdlib>

#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "io/native_h5.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_input(data, size, "input.h5");
  try {
    const immerse::NativeSummary s = immerse::read_native_summary(path);
    std::int64_t by_type = 0;
    for (const auto& [key, n] : s.cells_by_type_level) by_type += n;
    if (by_type != s.cells) fuzz::broken("cells by type and level do not add up to the cell count");
    if (s.nodes < 0 || s.cells < 0 || s.boundary_faces < 0 || s.tri4tri < 0 || s.quad4quad < 0 ||
        s.quad2quad < 0)
      fuzz::broken("negative count");
  } catch (const immerse::InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: unexpected exception: %s\n", e.what());
    std::abort();
  }
  // A file or object left open would be what the next H5Fopen of the same
  // path gets back, stale.
  if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != 0) fuzz::broken("HDF5 objects left open");
  return 0;
}
