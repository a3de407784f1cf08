// Checked JSON access: paths, each check's message (the texts the readers' tests pin go
// through here), parse errors with their byte, files.
#include "splatrig/io/json_fields.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_support.h"

namespace splatrig::io::json_fields {
namespace {

// The message of a failed result, "" when it succeeded.
template <class T>
std::string error_of(const Result<T>& r) {
  return r ? std::string() : r.status().message();
}
std::string error_of(const Status& s) {
  return s ? std::string() : s.message();
}

TEST(JsonFields, PathsAndErrors) {
  EXPECT_EQ(child_path("", "joints"), "joints");
  EXPECT_EQ(child_path("joints[3]", "position"), "joints[3].position");
  EXPECT_EQ(child_path("$", "runs"), "$.runs");
  EXPECT_EQ(index_path("joints", 3), "joints[3]");
  EXPECT_EQ(index_path("", 0), "[0]");
  EXPECT_EQ(child_path(index_path("", 0), "fx"), "[0].fx");
  const Status s = field_error("a.b[2]", "must be a number");
  EXPECT_EQ(s.code(), ErrorCode::kBadFormat);
  EXPECT_EQ(s.message(), "JSON field 'a.b[2]': must be a number");
  EXPECT_TRUE(s.file().empty());
}

TEST(JsonFields, MembersAndValues) {
  const Json j = Json::parse(R"({"n": 2.5, "i": 7, "neg": -1, "s": "x", "v": [1, 2, 3],
      "v2": [1, 2], "vs": [1, "2", 3], "m": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
      "m2": [[1, 0, 0], [0, 1], [0, 0, 1]], "ms": [[1, 0, 0], [0, 1, 0], [0, 0, null]]})");
  EXPECT_EQ(**member(j, "", "n"), 2.5);
  EXPECT_EQ(error_of(member(j, "", "nope")), "JSON field 'nope': missing");
  EXPECT_EQ(error_of(member(j, "cam", "nope")), "JSON field 'cam.nope': missing");
  EXPECT_EQ(error_of(member(j["v"], "", "x")), "JSON field '(root)': must be an object");
  EXPECT_EQ(error_of(member(j["v"], "v", "x")), "JSON field 'v': must be an object");

  EXPECT_EQ(*finite_number(j["i"], "i"), 7.0);
  EXPECT_EQ(error_of(finite_number(j["s"], "s")), "JSON field 's': must be a number");
  EXPECT_EQ(*positive_number(j["n"], "n"), 2.5);
  EXPECT_EQ(error_of(positive_number(j["neg"], "neg")),
            "JSON field 'neg': must be a finite number > 0");
  EXPECT_EQ(error_of(positive_number(j["s"], "s")), "JSON field 's': must be a number");
  EXPECT_EQ(*integer_in_range(j["i"], "i", 1, 10), 7);
  for (const char* bad : {"n", "neg", "s"})
    EXPECT_EQ(error_of(integer_in_range(j[bad], bad, 1, 10)),
              std::string("JSON field '") + bad + "': must be an integer in 1..10");

  EXPECT_EQ(*vector3(j["v"], "v"), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(error_of(vector3(j["v2"], "v2")), "JSON field 'v2': must be an array of 3 numbers");
  EXPECT_EQ(error_of(vector3(j["vs"], "vs")), "JSON field 'vs[1]': must be a number");
  EXPECT_EQ(*matrix3(j["m"], "m"), Eigen::Matrix3d::Identity());
  EXPECT_EQ(error_of(matrix3(j["v2"], "v2")), "JSON field 'v2': must be 3 rows of 3 numbers");
  EXPECT_EQ(error_of(matrix3(j["v"], "v")), "JSON field 'v[0]': must be 3 rows of 3 numbers");
  EXPECT_EQ(error_of(matrix3(j["m2"], "m2")), "JSON field 'm2[1]': must be 3 rows of 3 numbers");
  EXPECT_EQ(error_of(matrix3(j["ms"], "ms")), "JSON field 'ms[2][2]': must be a number");

  const Json cam = Json::parse(R"({"fx": -50, "fy": 50})");
  EXPECT_EQ(*read_member(cam, "[0]", "fy", positive_number), 50.0);
  EXPECT_EQ(error_of(read_member(cam, "[0]", "fx", positive_number)),
            "JSON field '[0].fx': must be a finite number > 0");
  EXPECT_EQ(error_of(read_member(cam, "[0]", "cx", finite_number)), "JSON field '[0].cx': missing");
}

TEST(JsonFields, FormatMember) {
  const Json ours = Json::parse(R"({"format": "splatrig.pose/1"})");
  const Json other = Json::parse(R"({"format": "splatrig.pose/9"})");
  const Json none = Json::object();
  EXPECT_TRUE(check_format(ours, "splatrig.pose/1", true));
  EXPECT_TRUE(check_format(none, "splatrig.pose/1", false));
  EXPECT_EQ(error_of(check_format(none, "splatrig.pose/1", true)),
            "JSON field 'format': missing (expected \"splatrig.pose/1\")");
  EXPECT_EQ(error_of(check_format(other, "splatrig.pose/1", false, "[0]")),
            "JSON field '[0].format': unsupported, expected \"splatrig.pose/1\"");
}

TEST(JsonFields, ParsingNamesTheFileAndTheByte) {
  ASSERT_TRUE(parse_json_text(R"({"a": [1, 2]})", "a.json"));
  const Result<Json> bad = parse_json_text(R"({"a": [1, 2})", "a.json");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), ErrorCode::kBadFormat);
  EXPECT_EQ(bad.status().file(), "a.json");
  EXPECT_EQ(bad.status().message().rfind("not valid JSON: ", 0), 0u) << bad.status().message();
  EXPECT_EQ(bad.status().message().find("[json.exception"), std::string::npos);
  const Result<Json> overflow = parse_json_text(R"({"fx": 1e999})", "a.json");
  ASSERT_FALSE(overflow);
  EXPECT_NE(overflow.status().message().find("not valid JSON: number overflow"), std::string::npos)
      << overflow.status().message();

  splatrig::testing::TempDir tmp;
  std::ofstream(tmp.file("ok.json")) << R"({"n": 1})";
  const Result<Json> read = read_json_file(tmp.file("ok.json"));
  ASSERT_TRUE(read) << read.status().to_string();
  EXPECT_EQ((*read)["n"], 1);
  const Result<Json> missing = read_json_file(tmp.file("none.json"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.status().code(), ErrorCode::kUnreadable);
  EXPECT_EQ(missing.status().file(), tmp.file("none.json"));
}

}  // namespace
}  // namespace splatrig::io::json_fields
