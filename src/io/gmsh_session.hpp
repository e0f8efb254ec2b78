// The Gmsh SDK keeps global state: one session per read or write, opened and
// closed here (RAII), quiet on the terminal, with its log kept for errors.
#pragma once
#include <gmsh.h>

#include <string>
#include <vector>

namespace immerse {

struct GmshSession {
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 1);
    gmsh::logger::start();
  }
  ~GmshSession() {
    gmsh::logger::stop();
    gmsh::finalize();
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
  // The last error Gmsh logged, without its "Error: " prefix; "" if none.
  static std::string last_error() {
    std::vector<std::string> log;
    gmsh::logger::get(log);
    for (auto it = log.rbegin(); it != log.rend(); ++it)
      if (it->rfind("Error", 0) == 0) {
        const auto p = it->find(':');
        return p == std::string::npos ? *it : it->substr(p + 2);
      }
    return "";
  }
};

}  // namespace immerse
