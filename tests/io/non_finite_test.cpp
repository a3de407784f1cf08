// The writers' scans for values a format cannot hold (io/float_scan): on clouds big enough to be
// scanned on several threads, the first bad Gaussian is the one named, whichever chunk finds it;
// .spz refuses NaN but clamps infinite scales and SH; .sog refuses both.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "splatrig/io/sog.h"
#include "splatrig/io/spz.h"
#include "test_support.h"

namespace splatrig::io {
namespace {

constexpr std::size_t kGaussians = 120'000;  // 360K SH1 floats per channel set: several chunks

std::string spz_error(const GaussianCloud& c) {
  std::FILE* f = std::tmpfile();
  const Status s = write_spz(c, f);
  std::fclose(f);
  return s ? "" : s.message();
}

TEST(NonFinite, SpzNamesTheFirstNanAndClampsInfinities) {
  GaussianCloud c = testing::random_cloud(kGaussians, 1, 7, 0.5f);
  const std::size_t per = 3 * static_cast<std::size_t>(c.rest_count());
  c.sh_rest[110'000 * per + 2] = std::nanf("");
  c.sh_rest[20'001 * per] = std::nanf("");
  c.sh_rest[5 * per] = std::numeric_limits<float>::infinity();  // clamped, not refused
  EXPECT_EQ(spz_error(c), "spz: Gaussian 20001: SH is not finite");
  c.sh_rest[20'001 * per] = 0.5f;
  EXPECT_EQ(spz_error(c), "spz: Gaussian 110000: SH is not finite");
  c.sh_rest[110'000 * per + 2] = 0.5f;
  EXPECT_EQ(spz_error(c), "");
  c.pos[3 * 100'000 + 1] = std::numeric_limits<float>::infinity();  // positions must be finite
  EXPECT_EQ(spz_error(c), "spz: Gaussian 100000: position is not finite");
}

TEST(NonFinite, SogNamesTheFirstNonFiniteGaussian) {
  GaussianCloud c = testing::random_cloud(kGaussians, 0, 8, 0.5f);
  c.log_scale[3 * 119'999] = -std::numeric_limits<float>::infinity();
  c.log_scale[3 * 70'000 + 2] = std::nanf("");
  Result<std::vector<std::pair<std::string, std::vector<std::byte>>>> r = encode_sog(c);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kUsage);
  EXPECT_EQ(r.status().message(), "Gaussian 70000 has a non-finite value; SOG cannot hold it");
  c.log_scale[3 * 70'000 + 2] = 0.0f;
  r = encode_sog(c);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().message(), "Gaussian 119999 has a non-finite value; SOG cannot hold it");
}

}  // namespace
}  // namespace splatrig::io
