#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string_view>

#include "io/atomic_file.hpp"

#include "core/error.hpp"
#include "io/writers.hpp"

namespace immerse {

namespace {
bool ends_with(std::string_view s, std::string_view e) {
  return s.size() >= e.size() && s.substr(s.size() - e.size()) == e;
}
}  // namespace

Format format_from_path(const std::string& path) {
  std::string_view p(path);
  while (p.size() > 1 && p.back() == '/') p.remove_suffix(1);
  if (ends_with(p, ".fsdm.h5")) return Format::Fsdm;
  if (ends_with(p, ".h5")) return Format::Native;
  if (ends_with(p, ".cgns")) return Format::Cgns;
  if (ends_with(p, ".msh")) return Format::Msh;
  if (ends_with(p, "polyMesh")) return Format::PolyMesh;
  throw InputError("", "output '" + path +
                           "': cannot tell the format (use .h5, .fsdm.h5, .cgns, .msh, a path "
                           "ending in polyMesh, or --format)");
}

const char* format_name(Format f) {
  switch (f) {
    case Format::Native: return "native";
    case Format::Fsdm: return "fsdm";
    case Format::Cgns: return "cgns";
    case Format::Msh: return "msh";
    case Format::PolyMesh: return "polymesh";
  }
  return "?";
}

namespace {

// Creates and removes a file in `dir`: the permission bits do not tell
// (root passes access(W_OK) on a read-only mount, /proc included).
void probe_writable(const std::filesystem::path& dir, const std::string& path) {
  const std::string probe = (dir / (".immerse-probe-" + std::to_string(getpid()))).string();
  const int fd = open(probe.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0600);
  if (fd < 0) throw OutputError(path, std::string("cannot create a file in its directory: ") + std::strerror(errno));
  close(fd);
  unlink(probe.c_str());
}

}  // namespace

void check_output_path(const std::string& path, Format f) {
  namespace fs = std::filesystem;
  if (f != Format::PolyMesh) {
    AtomicFile probe(path);  // checks the folder and that no directory is in the way
    probe_writable(fs::absolute(path).parent_path(), path);
    return;
  }
  // A polyMesh is a directory; its parent (constant/) is created if missing.
  fs::path target = fs::path(path).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  std::error_code ec;
  const fs::path parent = fs::absolute(target).parent_path();
  if (!fs::is_directory(parent, ec) && !fs::is_directory(parent.parent_path(), ec))
    throw OutputError(path, "directory does not exist");
  if (fs::exists(target, ec) && !fs::is_directory(target, ec))
    throw OutputError(path, "exists and is not a directory");
  probe_writable(fs::is_directory(parent, ec) ? parent : parent.parent_path(), path);
}

Format parse_format(const std::string& name) {
  for (Format f : {Format::Native, Format::Fsdm, Format::Cgns, Format::Msh, Format::PolyMesh})
    if (name == format_name(f)) return f;
  throw InputError("", "unknown format '" + name + "' (native, fsdm, cgns, msh, polymesh)");
}

}  // namespace immerse
