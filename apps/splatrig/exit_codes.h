// Exit codes of the splatrig CLI, one per error class (documented in `splatrig --help`).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "splatrig/core/status.h"

namespace splatrig::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,     // a bug: please report it
  kExitUsage = 2,        // bad arguments
  kExitUnreadable = 3,   // input missing or unreadable
  kExitBadFormat = 4,    // input readable but invalid
  kExitWriteFailed = 5,  // output could not be written
  kExitNoPerson = 6,     // detect: no person found in at least one input (output still written)
  kExitMismatch = 7,     // detect --compare: a result is outside the accuracy bounds
};

inline int exit_code_for(const Status& s) {
  switch (s.code()) {
    case ErrorCode::kOk: return kExitOk;
    case ErrorCode::kUsage: return kExitUsage;
    case ErrorCode::kUnreadable: return kExitUnreadable;
    case ErrorCode::kBadFormat: return kExitBadFormat;
    case ErrorCode::kWriteFailed: return kExitWriteFailed;
  }
  return kExitInternal;
}

// Prints "splatrig: error: <status>" on one line and returns the matching exit code.
inline int report(const Status& s) {
  if (s.is_ok()) return kExitOk;
  std::fprintf(stderr, "splatrig: error: %s\n", s.to_string().c_str());
  return exit_code_for(s);
}

// Prints "splatrig: warning: <file>: <text>" for each warning a reader gave.
inline void print_warnings(const std::string& file, const std::vector<std::string>& warnings) {
  for (const auto& w : warnings)
    std::fprintf(stderr, "splatrig: warning: %s: %s\n", file.c_str(), w.c_str());
}

constexpr const char* kExitCodeHelp =
    "Exit codes: 0 ok, 2 usage error, 3 unreadable input, 4 bad input format, 5 write failed, "
    "6 no person detected (detect), 7 outside the accuracy bounds (detect --compare), "
    "1 internal error.";

}  // namespace splatrig::cli
