#include "app/huge_pages.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace immerse {

void prefer_huge_pages(char** argv) {
  const char* off = std::getenv("IMMERSE_SMALL_PAGES");
  if (off && std::strcmp(off, "0") != 0) return;
  const char* t = std::getenv("GLIBC_TUNABLES");
  if (t && std::strstr(t, "glibc.malloc.hugetlb")) return;  // set (by us or the user): keep it
  const std::string v = t && *t ? std::string(t) + ":glibc.malloc.hugetlb=1" : "glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", v.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);  // replaces the process; on failure go on as we are
}

}  // namespace immerse
