#pragma once
// A whole file, read-only, mapped rather than copied: a 300 MB file costs neither a copy nor the
// zeroing and page faults of a fresh 300 MB buffer (MAP_POPULATE maps its page-cache pages at
// once), and the caller's peak memory does not hold the file twice. Falls back to reading where
// mapping fails. Used by the mesh readers (src/io/readers.hpp) and readAer (src/bake/aer_file.cpp).
// The bytes are valid while the object lives; a file truncated by another process meanwhile is
// outside what any reader can defend against (a mapped read past the new end faults).
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "aer/error.hpp"

namespace aer {

class MappedFile {
 public:
  // Throws aer::Error "<path>: cannot open: <system message>" (or "is a directory").
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const int error_number = errno;
      ::close(fd);
      throw Error(path + ": cannot open: " + std::strerror(error_number));
    }
    if (S_ISDIR(st.st_mode)) {
      ::close(fd);
      throw Error(path + ": is a directory");
    }
    size_ = static_cast<size_t>(st.st_size);
    if (S_ISREG(st.st_mode) && size_ > 0) {
      void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (map != MAP_FAILED) {
        map_ = map;
        ::madvise(map_, size_, MADV_SEQUENTIAL);
        ::close(fd);
        return;
      }
    }
    // Not mappable (a pipe, a special file): read it.
    std::string bytes;
    char buffer[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n == 0) break;
      if (n < 0) {
        if (errno == EINTR) continue;
        const int error_number = errno;
        ::close(fd);
        throw Error(path + ": cannot read: " + std::strerror(error_number));
      }
      bytes.append(buffer, static_cast<size_t>(n));
    }
    ::close(fd);
    fallback_ = std::move(bytes);
    size_ = fallback_.size();
  }
  ~MappedFile() {
    if (map_ != nullptr) ::munmap(map_, size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::string_view view() const {
    return map_ != nullptr ? std::string_view(static_cast<const char*>(map_), size_) : fallback_;
  }
  const uint8_t* data() const { return reinterpret_cast<const uint8_t*>(view().data()); }
  size_t size() const { return size_; }

 private:
  void* map_ = nullptr;
  size_t size_ = 0;
  std::string fallback_;
};

}  // namespace aer
