#include "splatrig/io/file_bytes.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

namespace splatrig::io {

FileBytes::FileBytes(FileBytes&& o) noexcept { *this = std::move(o); }

FileBytes& FileBytes::operator=(FileBytes&& o) noexcept {
  if (this != &o) {
    if (map_) munmap(map_, size_);
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
    map_ = std::exchange(o.map_, nullptr);
    owned_ = std::move(o.owned_);
  }
  return *this;
}

FileBytes::~FileBytes() {
  if (map_) munmap(map_, size_);
}

FileBytes FileBytes::from_memory(std::span<const std::byte> bytes) {
  FileBytes f;
  f.owned_ = std::make_unique_for_overwrite<std::byte[]>(bytes.size() ? bytes.size() : 1);
  if (!bytes.empty()) std::memcpy(f.owned_.get(), bytes.data(), bytes.size());
  f.data_ = f.owned_.get();
  f.size_ = bytes.size();
  return f;
}

Result<FileBytes> FileBytes::open(const std::string& path) {
  auto fail = [&](const std::string& what) {
    return unreadable_error(what + ": " + std::strerror(errno)).with_file(path);
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return fail("cannot open");
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    Status s = fail("cannot stat");
    ::close(fd);
    return s;
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return unreadable_error("is a directory, not a file").with_file(path);
  }
  FileBytes f;
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    const auto n = static_cast<std::size_t>(st.st_size);
    // Large files are not populated up front (MAP_POPULATE builds every page table entry on
    // this one thread): read-ahead is asked for instead and the parallel decoders fault their
    // own ranges in. 1M SH3 ply read 1.25 -> 2-3.9 GB/s (BM_PlyReadFile, noisy machine).
    const bool large = n >= (std::size_t{32} << 20);
    void* m = mmap(nullptr, n, PROT_READ, MAP_PRIVATE | (large ? 0 : MAP_POPULATE), fd, 0);
    if (m != MAP_FAILED) {
      if (large) madvise(m, n, MADV_WILLNEED);
      ::close(fd);
      f.map_ = m;
      f.data_ = static_cast<const std::byte*>(m);
      f.size_ = n;
      return f;
    }
  }
  // Not mappable (pipe, empty file, special file): read it.
  std::vector<std::byte> buf;
  std::byte chunk[1 << 16];
  while (true) {
    const ssize_t r = ::read(fd, chunk, sizeof chunk);
    if (r < 0) {
      if (errno == EINTR) continue;
      Status s = fail("read error");
      ::close(fd);
      return s;
    }
    if (r == 0) break;
    buf.insert(buf.end(), chunk, chunk + r);
  }
  ::close(fd);
  return from_memory(buf);
}

std::string temporary_path_next_to(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::random_device rd;
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".tmp%08x", static_cast<unsigned>(rd()));
  std::string name = ".";  // built by append: gcc 12 warns falsely (-Wrestrict) on a + b + c
  name.append(target.filename().string()).append(suffix);
  return (dir / name).string();
}

Status write_file_atomic(const std::string& path, const WriteFn& write) {
  const std::string tmp = temporary_path_next_to(path);

  std::FILE* out = std::fopen(tmp.c_str(), "wbx");
  if (!out)
    return write_error(std::string("cannot create output: ") + std::strerror(errno)).with_file(path);
  std::setvbuf(out, nullptr, _IOFBF, 1 << 20);
  Status s = write(out);
  if (s && std::ferror(out))
    s = write_error(std::string("write error: ") + std::strerror(errno));
  if (std::fclose(out) != 0 && s)
    s = write_error(std::string("write error on close: ") + std::strerror(errno));
  if (s && std::rename(tmp.c_str(), path.c_str()) != 0)
    s = write_error(std::string("cannot rename temporary file into place: ") +
                    std::strerror(errno));
  if (!s) {
    std::remove(tmp.c_str());
    if (s.file().empty()) s.with_file(path);
  }
  return s;
}

Status write_bytes_file_atomic(const std::string& path, std::span<const std::byte> bytes,
                               std::string_view what) {
  return write_file_atomic(path, [&](std::FILE* out) -> Status {
    if (std::fwrite(bytes.data(), 1, bytes.size(), out) != bytes.size())
      return write_error(what.empty() ? std::string("short write")
                                      : std::string(what) + ": write failed");
    return {};
  });
}

Status write_text_file_atomic(const std::string& path, std::string_view text,
                              std::string_view what) {
  return write_bytes_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())), what);
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace splatrig::io
