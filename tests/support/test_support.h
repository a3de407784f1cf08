// Helpers shared by the test suite.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"

namespace splatrig::testing {

// SplitMix64: a tiny deterministic generator for test data.
struct TestRng {
  std::uint64_t s;
  double uniform(double lo, double hi);  // [lo, hi)
  float f(double lo, double hi) { return static_cast<float>(uniform(lo, hi)); }
};

// A random cloud for format tests: positions in ±2, log-scales in [-6, -2), SH DC in ±1.5,
// unnormalised quaternion components in ±1, opacity logits in ±4, SH rest in ±sh_abs_max.
GaussianCloud random_cloud(std::size_t n, int degree, std::uint64_t seed, float sh_abs_max);

// True in AddressSanitizer builds (gcc or clang): heavy tests run a smaller share there.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// ../shared next to the checkout (SPLATRIG_SHARED_DIR), or nullopt when it is absent.
std::optional<std::filesystem::path> shared_dir();

// Skips the current test with a clear message when ../shared is absent. Use as a statement.
#define SPLATRIG_REQUIRE_SHARED(var)                                                       \
  const auto var##_opt = ::splatrig::testing::shared_dir();                                \
  if (!var##_opt) GTEST_SKIP() << "../shared test material is absent (set SPLATRIG_SHARED_DIR)"; \
  const std::filesystem::path var = *var##_opt

// A fresh empty directory, removed with its contents on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Names of the entries in the directory (to check nothing partial was left).
  std::vector<std::string> entries() const;

 private:
  std::filesystem::path path_;
};

std::vector<std::byte> read_bytes(const std::string& path);
// The characters of s as bytes (safe for an empty s).
std::vector<std::byte> bytes_of(std::string_view s);
void write_bytes(const std::string& path, std::span<const std::byte> bytes);
// Runs a FILE* writer into a temporary file and returns what it wrote (the writer's failure and
// a short read are test failures).
std::vector<std::byte> capture(const std::function<Status(std::FILE*)>& write);

// Runs a shell command; its stdout without trailing newlines ("" if it cannot start).
std::string run_command(const std::string& command);
// True when the program is on PATH (e.g. "ffprobe").
bool have_program(const std::string& name);
// "width,height,frames" of a video's first stream, frames counted by decoding (ffprobe).
std::string probe_video(const std::string& file);

// Runs the splatrig CLI with args; captures exit code, stdout and stderr.
struct CliRun {
  int exit_code = -1;
  std::string out, err;
};
CliRun run_cli(const std::vector<std::string>& args);
// Newlines in s: a CLI error must be exactly one line.
int count_lines(const std::string& s);

}  // namespace splatrig::testing
