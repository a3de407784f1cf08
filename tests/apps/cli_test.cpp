// The CLI end to end: help, version, exit codes per error class, one-line errors, no partial
// output, and the subcommands doing their job.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "splatrig/io/splat_file.h"
#include "test_support.h"

namespace splatrig {
namespace {

using testing::count_lines;
using testing::run_cli;
using testing::TempDir;

TEST(Cli, HelpAndVersion) {
  const auto help = run_cli({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* sub : {"info", "convert", "transform", "synth", "Exit codes"})
    EXPECT_NE(help.out.find(sub), std::string::npos) << sub;
  for (const char* sub : {"info", "convert", "transform", "synth"}) {
    const auto h = run_cli({sub, "--help"});
    EXPECT_EQ(h.exit_code, 0) << sub;
    EXPECT_NE(h.out.find("Usage"), std::string::npos) << sub;
  }
  const auto t = run_cli({"transform", "--help"});
  EXPECT_NE(t.out.find("--rotate"), std::string::npos);
  const auto v = run_cli({"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("splatrig 0."), std::string::npos) << v.out;
}

TEST(Cli, ExitCodesPerErrorClass) {
  TempDir tmp;
  // usage
  EXPECT_EQ(run_cli({}).exit_code, 2);
  EXPECT_EQ(run_cli({"frobnicate"}).exit_code, 2);
  EXPECT_EQ(run_cli({"info"}).exit_code, 2);
  // unreadable
  const auto missing = run_cli({"info", tmp.file("nope.ply")});
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_EQ(count_lines(missing.err), 1) << missing.err;
  EXPECT_NE(missing.err.find("nope.ply: cannot open"), std::string::npos) << missing.err;
  // bad format
  testing::write_bytes(tmp.file("fake.ply"), std::as_bytes(std::span("GIF89a not a ply", 16)));
  const auto bad = run_cli({"info", tmp.file("fake.ply")});
  EXPECT_EQ(bad.exit_code, 4);
  EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("fake.ply: byte 0: has a .ply extension but is not a PLY"),
            std::string::npos) << bad.err;
  // write failure: the output directory does not exist
  ASSERT_EQ(run_cli({"synth", tmp.file("ok.ply"), "--count", "10"}).exit_code, 0);
  const auto wf = run_cli({"convert", tmp.file("ok.ply"), tmp.file("no/such/dir/out.ply")});
  EXPECT_EQ(wf.exit_code, 5) << wf.err;
  EXPECT_EQ(count_lines(wf.err), 1) << wf.err;
  // a bad argument value is a usage error
  EXPECT_EQ(run_cli({"transform", tmp.file("ok.ply"), tmp.file("o.ply"), "--rotate", "w:3"}).exit_code, 2);
  EXPECT_EQ(run_cli({"transform", tmp.file("ok.ply"), tmp.file("o.ply"), "--scale", "0"}).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.ply")));
}

TEST(Cli, FailedRunLeavesNoOutput) {
  TempDir tmp;
  ASSERT_EQ(run_cli({"synth", tmp.file("a.ply"), "--count", "50"}).exit_code, 0);
  auto bytes = testing::read_bytes(tmp.file("a.ply"));
  bytes.resize(bytes.size() - 7);  // truncated
  testing::write_bytes(tmp.file("cut.ply"), bytes);
  const auto r = run_cli({"convert", tmp.file("cut.ply"), tmp.file("out.ply")});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  auto names = tmp.entries();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"a.ply", "cut.ply"}));
}

TEST(Cli, InfoJson) {
  TempDir tmp;
  ASSERT_EQ(run_cli({"synth", tmp.file("a.ply"), "--count", "1000", "--sh-degree", "2"}).exit_code, 0);
  const auto r = run_cli({"info", tmp.file("a.ply"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "splatrig.info/1");
  EXPECT_EQ(j["count"], 1000);
  EXPECT_EQ(j["sh_degree"], 2);
  EXPECT_EQ(j["properties"].size(), 3u + 3 + 3 + 24 + 1 + 3 + 4);
  EXPECT_EQ(j["file_bytes"], std::filesystem::file_size(tmp.file("a.ply")));
  // The synthetic cloud stands on y = 0 and is 1.7 m tall.
  EXPECT_NEAR(j["bbox"]["min"][1].get<double>(), 0.0, 0.08);  // sparse near the poles
  EXPECT_NEAR(j["bbox"]["max"][1].get<double>(), 1.7, 0.08);
  EXPECT_GT(j["robust_extent"].get<double>(), 1.4);
  const auto text = run_cli({"info", tmp.file("a.ply")});
  EXPECT_NE(text.out.find("gaussians:     1000"), std::string::npos) << text.out;
}

TEST(Cli, TransformMovesTheCloud) {
  TempDir tmp;
  ASSERT_EQ(run_cli({"synth", tmp.file("a.ply"), "--count", "500"}).exit_code, 0);
  const auto r = run_cli({"transform", tmp.file("a.ply"), tmp.file("b.ply"), "--rotate", "z:90",
                          "--scale", "2", "--translate", "1,2,3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto a = io::read_splat_file(tmp.file("a.ply"));
  auto b = io::read_splat_file(tmp.file("b.ply"));
  ASSERT_TRUE(a && b);
  for (std::size_t i = 0; i < a->cloud.size(); i += 37) {
    const float* p = &a->cloud.pos[i * 3];
    const float* q = &b->cloud.pos[i * 3];
    // z:90 maps (x, y, z) to (-y, x, z); then ×2, then +(1, 2, 3).
    EXPECT_NEAR(q[0], -2 * p[1] + 1, 1e-5);
    EXPECT_NEAR(q[1], 2 * p[0] + 2, 1e-5);
    EXPECT_NEAR(q[2], 2 * p[2] + 3, 1e-5);
    EXPECT_NEAR(b->cloud.log_scale[i * 3], a->cloud.log_scale[i * 3] + std::log(2.0f), 1e-5);
  }
  // --center puts the robust centre at the origin.
  ASSERT_EQ(run_cli({"transform", tmp.file("a.ply"), tmp.file("c.ply"), "--center"}).exit_code, 0);
  auto c = io::read_splat_file(tmp.file("c.ply"));
  const auto e = robust_extent(c->cloud);
  for (float v : e.center) EXPECT_NEAR(v, 0.0f, 1e-6f);
}

TEST(Cli, ConvertBetweenFormats) {
  TempDir tmp;
  ASSERT_EQ(run_cli({"synth", tmp.file("a.ply"), "--count", "300", "--sh-degree", "1"}).exit_code, 0);
  for (const char* out : {"b.splat", "b.compressed.ply"}) {
    const auto r = run_cli({"convert", tmp.file("a.ply"), tmp.file(out)});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto info = run_cli({"info", tmp.file(out), "--json"});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_EQ(nlohmann::json::parse(info.out)["count"], 300) << out;
  }
  // A .splat that is really a PLY is refused, naming the problem.
  std::filesystem::copy_file(tmp.file("a.ply"), tmp.file("fake.splat"));
  const auto r = run_cli({"info", tmp.file("fake.splat")});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("is a PLY file"), std::string::npos) << r.err;
  EXPECT_EQ(run_cli({"convert", tmp.file("a.ply"), tmp.file("a.obj")}).exit_code, 2);
}

TEST(Cli, SyntheticCloudIsDeterministic) {
  TempDir tmp;
  ASSERT_EQ(run_cli({"synth", tmp.file("a.ply"), "--count", "2000", "--seed", "9"}).exit_code, 0);
  ASSERT_EQ(run_cli({"synth", tmp.file("b.ply"), "--count", "2000", "--seed", "9"}).exit_code, 0);
  ASSERT_EQ(run_cli({"synth", tmp.file("c.ply"), "--count", "2000", "--seed", "10"}).exit_code, 0);
  EXPECT_EQ(testing::read_bytes(tmp.file("a.ply")), testing::read_bytes(tmp.file("b.ply")));
  EXPECT_NE(testing::read_bytes(tmp.file("a.ply")), testing::read_bytes(tmp.file("c.ply")));
}

}  // namespace
}  // namespace splatrig
