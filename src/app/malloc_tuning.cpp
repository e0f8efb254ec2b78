#include "app/malloc_tuning.hpp"

#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace immerse {

void tune_malloc(char** argv) {
  const char* off = std::getenv("IMMERSE_SMALL_PAGES");
  if (off && std::strcmp(off, "0") != 0) return;
  const char* t = std::getenv("GLIBC_TUNABLES");
  std::string v = t ? t : "";
  bool added = false;
  for (const char* kv : {"glibc.malloc.hugetlb=1", "glibc.malloc.mmap_max=0",
                         "glibc.malloc.trim_threshold=4611686018427387904", "glibc.malloc.arena_max=1",
                         "glibc.malloc.top_pad=33554432"}) {
    const std::string name(kv, std::strchr(kv, '=') + 1);  // "name=": a tunable the user set stays
    if (v.find(name) != std::string::npos) continue;
    v += v.empty() ? "" : ":";
    v += kv;
    added = true;
  }
  if (!added || setenv("GLIBC_TUNABLES", v.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);  // replaces the process; on failure go on as we are
}

void return_free_heap() { malloc_trim(0); }

}  // namespace immerse
