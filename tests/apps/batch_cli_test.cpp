// Batch runs (README "Batch runs"): the --frames shards of animate, turntable and transfer's
// side-by-side, put together, are the single run byte for byte: every frame file, and the GIF or
// MP4 that `encode` makes of them; shards may write one directory at the same time. Bad ranges:
// exit 2, one line, nothing written. The examples in examples/batch/ run here as far as they can
// without a cluster: the Slurm script as plain bash with the array variables set by hand, the GNU
// parallel script where parallel is installed, the Kubernetes manifest read for its shard count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "splatrig/pose/model_files.h"
#include "test_support.h"

namespace splatrig {
namespace {

namespace fs = std::filesystem;
using testing::count_lines;
using testing::read_bytes;
using testing::run_cli;
using testing::run_command;
using testing::TempDir;

const fs::path kExamples = fs::path(SPLATRIG_TESTS_DIR) / "../examples/batch";

// 3 key frames, --steps 3: 7 frames at 6 fps.
const char* kMotion = R"({"format": "splatrig.motion/1", "fps": 2, "frames": [
  {"commands": []},
  {"commands": [{"joint": 24, "axis": "x", "angle": -75}]},
  {"commands": [{"joint": 24, "axis": "x", "angle": -75}, {"joint": 26, "axis": "x", "angle": 45},
                {"joint": "left_shoulder", "axis": "y", "angle": 45}]}]})";

// Every file in a directory by name, with its bytes.
std::map<std::string, std::vector<std::byte>> files_in(const std::string& dir) {
  std::map<std::string, std::vector<std::byte>> files;
  for (const auto& e : fs::directory_iterator(dir))
    files[e.path().filename().string()] = read_bytes(e.path().string());
  return files;
}

// The same file names, each with the same bytes.
void expect_same_files(const std::string& want_dir, const std::string& got_dir) {
  const auto want = files_in(want_dir), got = files_in(got_dir);
  std::vector<std::string> want_names, got_names;
  for (const auto& [name, bytes] : want) want_names.push_back(name);
  for (const auto& [name, bytes] : got) got_names.push_back(name);
  ASSERT_EQ(got_names, want_names) << got_dir;
  for (const auto& [name, bytes] : want)
    EXPECT_TRUE(got.at(name) == bytes) << got_dir << "/" << name << " differs";
}

void expect_same_file(const std::string& want, const std::string& got) {
  ASSERT_TRUE(fs::exists(got)) << got;
  EXPECT_TRUE(read_bytes(want) == read_bytes(got)) << got << " differs from " << want;
}

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

// A rig of the 2000-Gaussian synthetic human (bind --no-align), a motion, and the single run of
// animate (frames, MP4, GIF) that the shards are compared with: made once for the suite.
class BatchCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto synth = run_cli({"synth", "-o", file("avatar.ply"), "--gaussians", "2000",
                                "--skeleton", file("skeleton.json")});
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
    const auto bind = run_cli({"bind", file("avatar.ply"), file("skeleton.json"), "-o", file("rig"),
                               "--no-align", "--seg-size", "64"});
    ASSERT_EQ(bind.exit_code, 0) << bind.err;
    std::ofstream(file("motion.json")) << kMotion;
    auto r = animate({"-o", file("full.mp4"), "--frames-dir", file("full")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_NE(r.err.find("7 frames at 48x64, 6 fps"), std::string::npos) << r.err;
    r = animate({"-o", file("full.gif")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static testing::CliRun animate(const std::vector<std::string>& more) {
    std::vector<std::string> args = {"animate", file("rig"), file("motion.json"), "--steps", "3",
                                     "--width", "48",        "--height",          "64"};
    args.insert(args.end(), more.begin(), more.end());
    return run_cli(args);
  }

  TempDir tmp;  // each test's outputs

 private:
  static TempDir* dir_;
};

TempDir* BatchCli::dir_ = nullptr;

TEST_F(BatchCli, AnimateShardsPutTogetherAreTheSingleRun) {
  // A:B ranges, open ends included, into one directory.
  for (const char* range : {"0:2", "2:5", "5:"}) {
    const auto r = animate({"-o", tmp.file("ab/"), "--frames", range});
    ASSERT_EQ(r.exit_code, 0) << range << ": " << r.err;
  }
  expect_same_files(file("full"), tmp.file("ab"));
  // I/S shards: the ranges floor(I*7/3)..floor((I+1)*7/3)-1.
  const char* spans[] = {"frames 0..1 of 7", "frames 2..3 of 7", "frames 4..6 of 7"};
  for (int i = 0; i < 3; ++i) {
    const auto r = animate({"-o", tmp.file("is"), "--frames", std::to_string(i) + "/3"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(spans[i]), std::string::npos) << r.err;
  }
  expect_same_files(file("full"), tmp.file("is"));
  // The merge: the single run's MP4 and GIF, byte for byte.
  auto r = run_cli(
      {"encode", tmp.file("ab"), "-o", tmp.file("merged.mp4"), "--fps", "6", "--count", "7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_file(file("full.mp4"), tmp.file("merged.mp4"));
  r = run_cli({"encode", tmp.file("is"), "-o", tmp.file("merged.gif"), "--fps", "6"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_file(file("full.gif"), tmp.file("merged.gif"));
}

// .ply and .spz (.sog, the same writer, takes seconds: its k-means).
TEST_F(BatchCli, SplatSequenceShardsPutTogetherAreTheSingleRun) {
  for (const std::string format : {"--ply", "--spz"}) {
    const std::string full = tmp.file("full" + format), shards = tmp.file("shards" + format);
    auto r = animate({"-o", full + "/", format});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* shard : {"0/2", "1/2"}) {
      r = animate({"-o", shards + "/", format, "--frames", shard});
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    expect_same_files(full, shards);
  }
}

TEST_F(BatchCli, TurntableShardsPutTogetherAreTheSingleRun) {
  // --frames N is still the orbit's length (as --count N).
  const std::vector<std::string> base = {"turntable", file("avatar.ply"), "--width", "32"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), base.begin(), base.end());
    return run_cli(more);
  };
  auto r = with({"-o", tmp.file("full/"), "--frames", "7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = with({"-o", tmp.file("full.gif"), "--count", "7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* range : {":3", "3:"}) {
    r = with({"-o", tmp.file("shards"), "--count", "7", "--frames", range});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  expect_same_files(tmp.file("full"), tmp.file("shards"));
  r = run_cli({"encode", tmp.file("shards"), "-o", tmp.file("merged.gif")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_file(tmp.file("full.gif"), tmp.file("merged.gif"));
}

// Three shards started at once into a directory none of them finds: each creates it or finds it
// made, and moves its frames in.
TEST_F(BatchCli, ShardsWriteOneDirectoryAtTheSameTime) {
  std::string command;
  for (int i = 0; i < 3; ++i)
    command += quoted(SPLATRIG_CLI_PATH) + " animate " + quoted(file("rig")) + " " +
               quoted(file("motion.json")) + " --steps 3 --width 48 --height 64 -o " +
               quoted(tmp.file("shared/")) + " --frames " + std::to_string(i) + "/3 2>/dev/null & ";
  run_command(command + "wait");
  expect_same_files(file("full"), tmp.file("shared"));
}

TEST_F(BatchCli, BadRangesAreRefusedWithNothingWritten) {
  auto expect_usage = [&](const testing::CliRun& r, const std::string& needle) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_TRUE(tmp.entries().empty()) << "something was written";
  };
  for (const char* bad : {"5:3", "3:3", "0:8", "7:", "x:2", "-1:2", "1:2:3", " 1:2", "", "4", "3/3",
                          "0/0", "1/", "0/8"})
    expect_usage(animate({"-o", tmp.file("out/"), "--frames", bad}),
                 "--frames '" + std::string(bad) + "'");
  // Out of range: the message names the run's frames.
  expect_usage(animate({"-o", tmp.file("out/"), "--frames", "6:9"}),
               "outside the run's 7 frames (0:7)");
  // A single-file output with --frames: refused, naming the frame directory and the merge.
  expect_usage(animate({"-o", tmp.file("anim.mp4"), "--frames", "0:2"}), "frame directory");
  expect_usage(animate({"-o", tmp.file("anim.gif"), "--frames", "0:2"}), "splatrig encode");
  expect_usage(
      run_cli({"turntable", file("avatar.ply"), "-o", tmp.file("spin.gif"), "--frames", "0:2"}),
      "splatrig encode");
  expect_usage(run_cli({"turntable", file("avatar.ply"), "-o", tmp.file("t/"), "--count", "7",
                        "--frames", "0:8"}),
               "--frames '0:8'");
  expect_usage(run_cli({"turntable", file("avatar.ply"), "-o", tmp.file("t/"), "--count", "7",
                        "--frames", "9"}),
               "--count");
  // transfer: only the side-by-side frames are split, into a directory (checked before any
  // input is read).
  expect_usage(run_cli({"transfer", tmp.file("clip.mp4"), "--rig", file("rig"), "-o",
                        tmp.file("m.json"), "--frames", "0:2"}),
               "--side-by-side DIR/");
  expect_usage(
      run_cli({"transfer", tmp.file("clip.mp4"), "--rig", file("rig"), "-o", tmp.file("m.json"),
               "--side-by-side", tmp.file("s.mp4"), "--frames", "0/2"}),
      "--side-by-side DIR/");
  expect_usage(run_cli({"transfer", tmp.file("clip.mp4"), "--rig", file("rig"), "-o",
                        tmp.file("m.json"), "--side-by-side", tmp.file("s/"), "--frames", "2:1"}),
               "empty");
}

TEST_F(BatchCli, EncodeNamesTheFirstMissingFrameAndWritesNothing) {
  for (const char* shard : {"0/3", "2/3"})
    ASSERT_EQ(animate({"-o", tmp.file("f/"), "--frames", shard}).exit_code, 0);
  auto r = run_cli({"encode", tmp.file("f"), "-o", tmp.file("a.mp4")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("frame_00002.png: missing: frames 0 to 6 are wanted"), std::string::npos)
      << r.err;
  // A missing last shard shows with --count.
  ASSERT_EQ(animate({"-o", tmp.file("g/"), "--frames", "0/2"}).exit_code, 0);
  r = run_cli({"encode", tmp.file("g"), "-o", tmp.file("a.mp4"), "--count", "7"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("frame_00003.png: missing"), std::string::npos) << r.err;
  r = run_cli({"encode", tmp.file("g"), "-o", tmp.file("again/")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  auto names = tmp.entries();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"f", "g"}));
}

// transfer: every shard tracks the whole clip and writes the whole motion (and --skeletons), the
// same bytes as the single run; the side-by-side frames are split. The clip: a turntable of a
// denser synthetic human, which BlazePose (lite) tracks. One thread: XNNPACK's thread pool spins,
// which costs seconds on a busy 2-core CI machine.
TEST_F(BatchCli, TransferShardsPutTogetherAreTheSingleRun) {
  if (!pose::model_path(pose::ModelKind::kPoseDetection).is_ok() ||
      !pose::model_path(pose::ModelKind::kPoseLandmarkLite).is_ok())
    GTEST_SKIP() << "pose models not fetched (scripts/fetch_models.sh)";
  ASSERT_EQ(run_cli({"synth", "-o", tmp.file("person.ply"), "--gaussians", "10000"}).exit_code, 0);
  auto r = run_cli({"turntable", tmp.file("person.ply"), "-o", tmp.file("clip.mp4"), "--count", "3",
                    "--width", "128"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto transfer = [&](const std::string& name, const std::vector<std::string>& more) {
    std::vector<std::string> args = {"transfer",    tmp.file("clip.mp4"),
                                     "--rig",       file("rig"),
                                     "--model",     "lite",
                                     "--height",    "64",
                                     "-o",          tmp.file(name + ".json"),
                                     "--skeletons", tmp.file(name + "_skeletons.json"),
                                     "--threads",   "1"};
    args.insert(args.end(), more.begin(), more.end());
    return run_cli(args);
  };
  r = transfer("full", {"--side-by-side", tmp.file("full/")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* range : {"0:1", "1:"}) {
    const std::string name = std::string("shard") + range[0];
    r = transfer(name, {"--side-by-side", tmp.file("shards/"), "--frames", range});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_same_file(tmp.file("full.json"), tmp.file(name + ".json"));
    expect_same_file(tmp.file("full_skeletons.json"), tmp.file(name + "_skeletons.json"));
  }
  expect_same_files(tmp.file("full"), tmp.file("shards"));
}

// examples/batch/slurm_array.sbatch is a bash script: run as three array tasks numbered from 1
// (the index arithmetic takes SLURM_ARRAY_TASK_MIN off), then the merge its header gives.
TEST_F(BatchCli, SlurmExampleShardsAndMergeAreTheSingleRun) {
  const std::string out = tmp.file("frames");
  for (int id = 1; id <= 3; ++id) {
    const std::string env =
        "SLURM_ARRAY_TASK_ID=" + std::to_string(id) +
        " SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3 SPLATRIG=" + quoted(SPLATRIG_CLI_PATH) +
        " RIG=" + quoted(file("rig")) + " MOTION=" + quoted(file("motion.json")) +
        " OUT=" + quoted(out) + " FPS=6 EXTRA='--steps 3 --width 48 --height 64'";
    EXPECT_EQ(run_command(env + " bash " + quoted((kExamples / "slurm_array.sbatch").string()) +
                          " 2>/dev/null && echo ok"),
              "ok")
        << "task " << id;
  }
  expect_same_files(file("full"), out);
  const auto r = run_cli({"encode", out, "-o", out + ".mp4", "--fps", "6"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_file(file("full.mp4"), out + ".mp4");
}

TEST_F(BatchCli, ParallelExampleShardsAndMergeAreTheSingleRun) {
  if (!testing::have_program("parallel")) GTEST_SKIP() << "GNU parallel is not installed";
  const std::string out = tmp.file("out");
  EXPECT_EQ(run_command("SPLATRIG=" + quoted(SPLATRIG_CLI_PATH) + " " +
                        quoted((kExamples / "parallel.sh").string()) + " " + quoted(file("rig")) +
                        " " + quoted(file("motion.json")) + " " + quoted(out) +
                        " 6 3 --steps 3 --width 48 --height 64 >/dev/null 2>&1 && echo ok"),
            "ok");
  expect_same_files(file("full"), out + "/frames");
  expect_same_file(file("full.mp4"), out + "/anim.mp4");
}

// The Indexed Job passes its pod's index as the shard, and its shard count is its completions.
TEST(BatchExamples, KubernetesJobShardsAreItsCompletions) {
  std::ifstream in(kExamples / "k8s_indexed_job.yaml");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  const std::string yaml = text.str();
  EXPECT_NE(yaml.find("completionMode: Indexed"), std::string::npos);
  EXPECT_NE(yaml.find("--frames \"$JOB_COMPLETION_INDEX/$SHARDS\""), std::string::npos);
  // The digits at a position (std::regex is avoided: GCC 12 warns inside it under the sanitizers).
  const auto digits_at = [&](size_t at) {
    size_t end = at;
    while (end < yaml.size() && std::isdigit(static_cast<unsigned char>(yaml[end]))) ++end;
    return yaml.substr(at, end - at);
  };
  const std::string completions_key = "\n  completions: ";
  const size_t completions_at = yaml.find(completions_key);
  ASSERT_NE(completions_at, std::string::npos);
  const std::string completions = digits_at(completions_at + completions_key.size());
  const std::string shards_key = "name: SHARDS\n";
  size_t value_at = yaml.find(shards_key);
  ASSERT_NE(value_at, std::string::npos);
  value_at += shards_key.size();
  while (value_at < yaml.size() && yaml[value_at] == ' ') ++value_at;
  ASSERT_EQ(yaml.compare(value_at, 8, "value: \""), 0) << "SHARDS' value on the next line";
  const std::string shards = digits_at(value_at + 8);
  ASSERT_FALSE(completions.empty());
  EXPECT_EQ(shards, completions);
}

}  // namespace
}  // namespace splatrig
