// BlazePose results as JSON (landmark_json.h).
#include "splatrig/pose/landmark_json.h"

namespace splatrig::pose {

nlohmann::ordered_json landmarks_json(const std::array<Landmark, kPoseLandmarkCount>& landmarks) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const Landmark& l : landmarks)
    a.push_back({{"x", l.x}, {"y", l.y}, {"z", l.z}, {"visibility", l.visibility}});
  return a;
}

nlohmann::ordered_json pose_result_json(const PoseResult& p) {
  nlohmann::ordered_json j;
  j["detected"] = p.detected;
  j["ranDetector"] = p.ran_detector;
  if (p.ran_detector && p.detected) j["detectionScore"] = p.detection_score;
  j["poseFlag"] = p.pose_flag;
  if (p.detected) {
    j["roi"] = {{"xCenter", p.roi.x_center},
                {"yCenter", p.roi.y_center},
                {"width", p.roi.width},
                {"height", p.roi.height},
                {"rotation", p.roi.rotation}};
    j["poseLandmarks"] = landmarks_json(p.landmarks);
    j["poseWorldLandmarks"] = landmarks_json(p.world);
  }
  return j;
}

}  // namespace splatrig::pose
