// splatrig/io/file_bytes.h — whole-file input and all-or-nothing output.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "splatrig/core/status.h"

namespace splatrig::io {

// A read-only view of a whole file: memory-mapped when possible (no copy), else read into an
// owned buffer. Movable, not copyable.
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(FileBytes&&) noexcept;
  FileBytes& operator=(FileBytes&&) noexcept;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes();

  // Opens path. Errors are kUnreadable and name the file.
  static Result<FileBytes> open(const std::string& path);
  // Wraps bytes already in memory (copied), for tests and fuzzers.
  static FileBytes from_memory(std::span<const std::byte> bytes);

  std::span<const std::byte> bytes() const { return {data_, size_}; }
  std::size_t size() const { return size_; }

 private:
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;              // non-null when mmapped
  std::unique_ptr<std::byte[]> owned_;
};

// Writes a file all or nothing: `write` fills a temporary file next to path, which is renamed
// onto path only if write returns ok and every byte reached the disk. On any failure the
// temporary is removed and path is untouched. Errors are kWriteFailed and name path.
using WriteFn = std::function<Status(std::FILE* out)>;
Status write_file_atomic(const std::string& path, const WriteFn& write);

// Writes bytes (or text, unchanged: no newline translation) to path all or nothing, through
// write_file_atomic. A short write is kWriteFailed "<what>: write failed", or "short write" when
// `what` is empty; every error names path.
Status write_bytes_file_atomic(const std::string& path, std::span<const std::byte> bytes,
                               std::string_view what = {});
Status write_text_file_atomic(const std::string& path, std::string_view text,
                              std::string_view what = {});

// A fresh hidden name in path's directory (".<name>.tmpXXXXXXXX"), for writing before a rename.
std::string temporary_path_next_to(const std::string& path);

// Lower-case extension of path including the dot (".ply"), or "" if none.
std::string lower_extension(const std::string& path);

}  // namespace splatrig::io
