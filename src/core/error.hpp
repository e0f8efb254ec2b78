// Error kinds, in three levels (see docs/architecture.md):
//  - InputError: the user's file or setting is wrong; the message names it.
//  - InternalError: an invariant of immerse itself failed (a bug).
//  - IMMERSE_ASSERT: debug-only checks on hot paths.
#pragma once
#include <cassert>
#include <stdexcept>
#include <string>

namespace immerse {

// A problem with what the user gave us. `what()` is one line:
// "<file>: <problem>" (or just "<problem>" when no file is involved).
class InputError : public std::runtime_error {
public:
  InputError(const std::string& file, const std::string& problem)
      : std::runtime_error(file.empty() ? problem : file + ": " + problem) {}
};

// Writing an output failed (disk full, missing directory, permissions).
class OutputError : public std::runtime_error {
public:
  OutputError(const std::string& file, const std::string& problem)
      : std::runtime_error(file + ": " + problem) {}
};

// An invariant of immerse failed: always a bug, never the user's input.
class InternalError : public std::logic_error {
public:
  explicit InternalError(const std::string& what) : std::logic_error("internal error: " + what) {}
};

#define IMMERSE_ASSERT(cond) assert(cond)

// Always-on check with context, for invariants that are cheap to verify.
#define IMMERSE_VERIFY(cond, msg)                                                      \
  do {                                                                                 \
    if (!(cond)) throw ::immerse::InternalError(std::string(msg) + " [" #cond "]");    \
  } while (0)

}  // namespace immerse
