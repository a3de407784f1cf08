// splatrig eval --skinning: the table, JSON, pictures, and errors, on a synthetic GT folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../eval/synthetic_gt.h"
#include "test_support.h"

namespace splatrig {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

TEST(EvalSkinningCli, PrintsTheTableAndWritesPictures) {
  testing::TempDir dir;
  const fs::path gt = dir.path() / "gt_avatar";
  fs::create_directories(gt);
  eval::synthetic_gt::write_folder(gt, 3000);
  const testing::CliRun r =
      run_cli({"eval", "--skinning", gt.string(), "--pictures", dir.file("pics")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("weight distance to GT: hard"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("synthetic_3"), std::string::npos) << r.out;
  for (int k = 1; k <= 3; ++k)
    EXPECT_TRUE(fs::exists(dir.path() / "pics" / ("gt_avatar_posed" + std::to_string(k) + ".png")))
        << k;
}

TEST(EvalSkinningCli, JsonOnStdout) {
  testing::TempDir dir;
  eval::synthetic_gt::write_folder(dir.path(), 2000);
  // The synthetic GT's weights are nearest-bone binding's: with that binding LBS is exact.
  const testing::CliRun r =
      run_cli({"eval", "--skinning", dir.path().string(), "--json", "--binding", "nearest"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "splatrig.skinning_eval/1");
  ASSERT_EQ(j["avatars"].size(), 1u);
  EXPECT_EQ(j["avatars"][0]["poses"].size(), 3u);
  EXPECT_LT(j["avatars"][0]["poses"][0]["lbs"]["max_cm"].get<double>(), 0.01);
  EXPECT_EQ(j["summary"]["poses"], 3);
}

TEST(EvalSkinningCli, ErrorsAreOneLine) {
  testing::TempDir dir;
  testing::CliRun r = run_cli({"eval", "--skinning", dir.file("absent")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(testing::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("gt.json"), std::string::npos) << r.err;
  r = run_cli({"eval", "some_rig", "--skinning", dir.path().string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"eval"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--skinning"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace splatrig
