// splatrig — rig and animate 3D Gaussian Splatting human avatars.
#include <cstdio>
#include <exception>

#include "commands.h"
#include "exit_codes.h"

int main(int argc, char** argv) {
  using namespace splatrig::cli;
  CLI::App app{
      "splatrig " SPLATRIG_VERSION
      " — rig and animate 3D Gaussian Splatting human avatars.\n"
      "Reads INRIA 3DGS .ply (SH degree 0-3, ascii/binary), PlayCanvas compressed .ply, .splat "
      "glTF splats (.glb, .gltf) and Niantic .spz; writes them all. Renders PNG/JPEG images and GIF/MP4 "
      "turntables; exports rigged, animated avatars as glTF.",
      "splatrig"};
  app.set_version_flag("--version", "splatrig " SPLATRIG_VERSION);
  app.require_subcommand(1);
  app.footer(kExitCodeHelp);
  Action run;
  add_info_command(app, run);
  add_convert_command(app, run);
  add_transform_command(app, run);
  add_synth_command(app, run);
  add_render_command(app, run);
  add_turntable_command(app, run);
  add_encode_command(app, run);
  add_align_command(app, run);
  add_bind_command(app, run);
  add_pose_command(app, run);
  add_animate_command(app, run);
  add_detect_command(app, run);
  add_rig_command(app, run);
  add_transfer_command(app, run);
  add_eval_command(app, run);
  add_export_command(app, run);
  add_view_command(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "splatrig: error: %s (see --help)\n", e.what());
    return kExitUsage;
  }
  try {
    return run ? run() : kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "splatrig: internal error: %s\n", e.what());
    return kExitInternal;
  }
}
