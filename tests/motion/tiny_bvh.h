// A tiny BVH clip in CMU names for the motion tests (transfer, motion sources).
#pragma once

#include <fstream>
#include <string>

namespace splatrig::motion::test_clips {

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A tiny BVH in CMU names: hips with legs, spine to arms and head.
inline std::string tiny_bvh(const char* left_thigh_name) {
  std::string s = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  auto chain = [&](const char* side, double x) {
    const std::string l = std::string(side) == "Left" ? left_thigh_name : "RightUpLeg";
    s += " JOINT " + l + "\n {\n  OFFSET " + std::to_string(x) + " -5 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n";
    s += "  JOINT " + std::string(side) + "Leg\n  {\n   OFFSET 0 -40 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n";
    s += "   JOINT " + std::string(side) + "Foot\n   {\n    OFFSET 0 -40 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n";
    s += "    JOINT " + std::string(side) + "ToeBase\n    {\n     OFFSET 0 -5 12\n     CHANNELS 3 Zrotation Xrotation Yrotation\n     End Site\n     {\n      OFFSET 0 0 3\n     }\n    }\n   }\n  }\n }\n";
  };
  chain("Left", 10);
  chain("Right", -10);
  s += " JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n";
  auto arm = [&](const char* side, double x) {
    s += "  JOINT " + std::string(side) + "Arm\n  {\n   OFFSET " + std::to_string(x) + " 40 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n";
    s += "   JOINT " + std::string(side) + "ForeArm\n   {\n    OFFSET " + std::to_string(x * 1.5) + " 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n";
    s += "    JOINT " + std::string(side) + "Hand\n    {\n     OFFSET " + std::to_string(x * 1.5) + " 0 0\n     CHANNELS 3 Zrotation Xrotation Yrotation\n     End Site\n     {\n      OFFSET " + std::to_string(x * 0.5) + " 0 0\n     }\n    }\n   }\n  }\n";
  };
  arm("Left", 18);
  arm("Right", -18);
  s += "  JOINT Head\n  {\n   OFFSET 0 50 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 15 0\n   }\n  }\n }\n}\n";
  const int channels = 6 + 3 * (4 * 2 + 1 + 3 * 2 + 1);
  s += "MOTION\nFrames: 3\nFrame Time: 0.0333333\n";
  for (int f = 0; f < 3; ++f) {
    for (int c = 0; c < channels; ++c) s += (c == 7 + 3 * 1 ? std::to_string(30 * f) : std::string("0")) + " ";
    s += "\n";
  }
  return s;
}

}  // namespace splatrig::motion::test_clips
