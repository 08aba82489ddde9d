#include "porosph/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <system_error>

#include "porosph/core/error.hpp"

namespace porosph {

namespace {

/// Text of a system error number (thread-safe, unlike strerror).
std::string errno_text(int err) { return std::generic_category().message(err); }

[[noreturn]] void throw_io(const std::filesystem::path& file, std::string_view what, int err) {
  throw IoError(
      fmt::format("cannot write '{}': {} failed: {}", file.string(), what, errno_text(err)));
}

/// Writes all of `bytes` to `fd`, retrying short writes and EINTR. Returns 0 or an errno value.
int write_all(int fd, std::string_view bytes) {
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return ENOSPC;  // no progress: treat as a full device
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  return 0;
}

/// Writes, fsyncs and closes `tmp`. Returns "" on success, else the name of the failed call
/// with its errno in `err`. The descriptor is always closed.
std::string_view fill_temp(const std::filesystem::path& tmp, std::string_view bytes, int& err) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    err = errno;
    return "open of the temporary file";
  }
  std::string_view failed;
  if ((err = write_all(fd, bytes)) != 0) {
    failed = "write";
  } else if (::fsync(fd) != 0) {
    err = errno;
    failed = "fsync";
  }
  if (::close(fd) != 0 && failed.empty()) {
    err = errno;
    failed = "close";
  }
  return failed;
}

/// Best-effort fsync of the directory holding `file`, so the rename itself is durable.
void sync_parent(const std::filesystem::path& file) {
  std::filesystem::path dir = file.parent_path();
  if (dir.empty()) dir = ".";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);  // some file systems refuse fsync on directories; the data is already safe
  (void)::close(fd);
}

}  // namespace

void write_file_atomic(const std::filesystem::path& file, std::string_view bytes) {
  std::filesystem::path tmp = file;
  tmp += fmt::format(".tmp.{}", static_cast<long>(::getpid()));
  int err = 0;
  std::string_view failed = fill_temp(tmp, bytes, err);
  if (failed.empty() && ::rename(tmp.c_str(), file.c_str()) != 0) {
    err = errno;
    failed = "rename of the temporary file";
  }
  if (!failed.empty()) {
    (void)::unlink(tmp.c_str());  // may not exist (open failed); nothing else to do
    throw_io(file, failed, err);
  }
  sync_parent(file);
}

void ensure_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!ec && std::filesystem::is_directory(dir, ec)) return;
  const std::string why = ec ? ec.message() : std::string("exists and is not a directory");
  throw IoError(fmt::format("cannot create output directory '{}': {}", dir.string(), why));
}

}  // namespace porosph
