// splatrig convert IN OUT
#include <cstdio>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "splatrig/io/splat_file.h"

namespace splatrig::cli {

namespace {

struct ConvertArgs {
  std::string input, output;
};

int run_convert(const ConvertArgs& a) {
  Result<io::LoadedSplats> loaded = io::read_splat_file(a.input);
  if (!loaded) return report(loaded.status());
  print_warnings(a.input, loaded->info.warnings);
  if (Status s = io::write_splat_file(loaded->cloud, a.output); !s) return report(s);
  std::fprintf(stderr, "splatrig: wrote %zu Gaussians to %s\n", loaded->cloud.size(),
               a.output.c_str());
  return kExitOk;
}

}  // namespace

void add_convert_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Convert between splat formats, chosen by extension: .ply (INRIA), "
                 ".compressed.ply (PlayCanvas, lossy), .splat (SH above degree 0 dropped), "
                 ".glb / .gltf (glTF KHR_gaussian_splatting, float32), .spz (Niantic, lossy: "
                 "versions 2-4 read, version 4 written).");
  sub->add_option("IN", args->input, "Input splat file")->required();
  sub->add_option("OUT", args->output, "Output splat file (written atomically)")->required();
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_convert(*args); }; });
}

}  // namespace splatrig::cli
