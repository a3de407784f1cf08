// Rig directories written all or nothing (rig_dir.h): a temporary directory next to the target,
// then a rename, or the files moved into an existing rig one by one, rig.json last.
#include <filesystem>
#include <system_error>
#include <utility>

#include "splatrig/io/file_bytes.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::rig {

namespace {

namespace fs = std::filesystem;

// "out/rig/" names the same directory as "out/rig"; empty when the name is.
fs::path normal_dir(const std::string& dir_text) {
  fs::path dir = fs::path(dir_text).lexically_normal();
  if (!dir.has_filename()) dir = dir.parent_path();
  return dir;
}

// A temporary directory removed with its contents unless released.
struct TempDirGuard {
  explicit TempDirGuard(fs::path p) : path(std::move(p)) {}
  TempDirGuard(const TempDirGuard&) = delete;
  TempDirGuard& operator=(const TempDirGuard&) = delete;
  ~TempDirGuard() {
    if (path.empty()) return;
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

}  // namespace

Status check_rig_dir_output(const std::string& dir_text) {
  const fs::path dir = normal_dir(dir_text);
  if (dir.empty()) return usage_error("the rig directory name is empty");
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      return usage_error("the rig directory '" + dir_text + "' exists and is not a directory");
    if (!fs::exists(dir / "rig.json", ec) && !fs::is_empty(dir, ec))
      return usage_error("the rig directory '" + dir_text +
                         "' exists and is not a rig directory (no rig.json); not overwriting it");
  }
  return Status::ok();
}

Status write_rig_dir_atomic(const RigData& rig, const std::string& dir_text,
                            const std::vector<std::pair<std::string, io::Image>>& images,
                            const std::vector<std::pair<std::string, std::string>>& texts) {
  if (Status s = check_rig_dir_output(dir_text); !s) return s;
  const fs::path dir = normal_dir(dir_text);
  std::error_code ec;
  const bool exists = fs::exists(dir, ec);
  TempDirGuard tmp{io::temporary_path_next_to(dir.string())};
  if (Status s = write_rig_dir(rig, tmp.path.string()); !s) return s;
  for (const auto& [name, image] : images) {
    fs::create_directories((tmp.path / name).parent_path(), ec);
    if (Status s = io::write_image(image, (tmp.path / name).string()); !s) return s;
  }
  for (const auto& [name, text] : texts) {
    fs::create_directories((tmp.path / name).parent_path(), ec);
    if (Status s = io::write_text_file_atomic((tmp.path / name).string(), text); !s) return s;
  }

  if (!exists) {
    fs::rename(tmp.path, dir, ec);
    if (ec)
      return write_error("cannot create the rig directory: " + ec.message()).with_file(dir_text);
    tmp.path.clear();
    return Status::ok();
  }
  // Into an existing rig: file by file, rig.json last (a directory without it is incomplete).
  std::vector<std::string> names = {"avatar.ply", "skeleton.json", "binding.bin"};
  if (rig.weights)
    names.push_back("weights.bin");
  else
    fs::remove(dir / "weights.bin", ec);  // an old rig's weights would not match
  for (const auto& e : images) names.push_back(e.first);
  for (const auto& e : texts) names.push_back(e.first);
  names.push_back("rig.json");
  fs::remove(dir / "rig.json", ec);  // marks the old rig incomplete while its files are replaced
  // An old report would mix with the new one: it goes when a new one comes.
  for (const std::string& name : names)
    if (name.rfind("report/", 0) == 0) {
      fs::remove_all(dir / "report", ec);
      break;
    }
  for (const std::string& name : names) {
    fs::create_directories((dir / name).parent_path(), ec);
    fs::rename(tmp.path / name, dir / name, ec);
    if (ec)
      return write_error("cannot replace the file: " + ec.message())
          .with_file((dir / name).string());
  }
  return Status::ok();
}

}  // namespace splatrig::rig
