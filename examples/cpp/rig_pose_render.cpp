// Rig an avatar, pose it, render a PNG: splatrig as a library (find_package(splatrig)).
//   rig_pose_render AVATAR.ply OUT.png [JOINT:AXIS:DEG ...]   (default: right leg kicks forward)
#include <cstdio>
#include <vector>

#include "splatrig/splatrig.h"

using namespace splatrig;

static int fail(const Status& s) {
  std::fprintf(stderr, "rig_pose_render: %s\n", s.to_string().c_str());
  return 1;
}

int main(int argc, char** argv) {
  if (argc < 3) return std::fprintf(stderr, "usage: %s AVATAR OUT.png [JOINT:AXIS:DEG ...]\n", argv[0]), 2;
  Result<io::LoadedSplats> file = io::read_splat_file(argv[1]);  // .ply .spz .sog .splat .glb ...
  if (!file) return fail(file.status());

  // Orientation, 8 views, BlazePose, triangulation, contact-aware binding (needs the models:
  // scripts/fetch_models.sh), then smooth skin weights.
  Result<autorig::AutoRigResult> rigged = autorig::auto_rig(std::move(file->cloud), argv[1], {});
  if (!rigged) return fail(rigged.status());
  if (!rigged->person_found) return std::fprintf(stderr, "no person: %s\n", rigged->failure.c_str()), 1;
  rig::RigData& r = rigged->rig;
  if (Status s = rig::add_smooth_weights(r); !s) return fail(s);

  std::vector<rig::RotationCommand> commands;
  for (int i = 3; i < argc; ++i) {
    Result<rig::RotationCommand> c = rig::parse_command_string(argv[i]);
    if (!c) return fail(c.status());
    commands.push_back(*c);
  }
  if (commands.empty()) commands = {*rig::parse_command_string("right_hip:x:-75"),
                                    *rig::parse_command_string("right_knee:x:45")};
  Result<rig::Pose> pose = rig::pose_from_commands(commands);
  if (!pose) return fail(pose.status());
  GaussianCloud posed;
  if (Status s = rig::pose_avatar(r, *pose, rig::Skinning::kDualQuaternion, 0, posed); !s) return fail(s);

  // Front view, framed on the rest avatar with room for the moved limbs.
  const render::Camera camera = render::orbit_camera(r.avatar, 0, 0, {.width = 384, .height = 512, .margin = 0.14});
  render::Renderer renderer;
  render::Frame frame;
  if (Status s = renderer.render(posed, camera, {}, &frame); !s) return fail(s);
  if (Status s = io::write_image(render::to_image(frame), argv[2]); !s) return fail(s);
  std::printf("rigged %zu Gaussians on %u bones (%s), posed with %zu rotations, wrote %s\n",
              posed.size(), r.binding.bone_count, rigged->units.c_str(), commands.size(), argv[2]);
  return 0;
}
