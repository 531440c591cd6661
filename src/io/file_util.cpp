// Atomic file output. DESIGN "Conventions": no partial output file on any failure, so every writer
// goes through here: the bytes land in a temporary file beside the target (same directory, hence
// the same file system, so rename() is atomic), are fsync'ed, and only then replace the target.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "aer/io.hpp"

namespace aer {

namespace {

[[noreturn]] void fail(const std::string& path, int error_number) {
  throw Error(path + ": cannot write: " + std::strerror(error_number));
}

// umask() can only be read by setting it, which races with other threads creating files; Linux
// reports it in /proc/self/status instead. 022 is the usual default when that is unavailable.
mode_t processUmask() {
  FILE* status = std::fopen("/proc/self/status", "r");
  if (status == nullptr) return 022;
  char line[256];
  unsigned mask = 022;
  while (std::fgets(line, sizeof line, status) != nullptr) {
    if (std::sscanf(line, "Umask: %o", &mask) == 1) break;
  }
  std::fclose(status);
  return static_cast<mode_t>(mask & 0777);
}

// The temporary file of the write in progress. g_pending is 1 while g_pending_name holds it;
// written by the writer that claimed it (0 -> 2 -> 1), read by signal handlers.
char g_pending_name[4096];
std::atomic<int> g_pending{0};
static_assert(std::atomic<int>::is_always_lock_free, "read from a signal handler");

// Claims the slot for `name` (false when another write holds it or the name does not fit).
bool trackPending(const std::string& name) {
  if (name.size() >= sizeof g_pending_name) return false;
  int expected = 0;
  if (!g_pending.compare_exchange_strong(expected, 2)) return false;
  std::memcpy(g_pending_name, name.c_str(), name.size() + 1);
  g_pending.store(1);
  return true;
}

extern "C" void removeAndDie(int signal_number) {
  removePendingTempFile();
  // SA_RESETHAND restored the default action; the signal is blocked until we return, and then
  // ends the process as it would have without this handler.
  std::raise(signal_number);
}

}  // namespace

void removePendingTempFile() noexcept {
  if (g_pending.load() == 1) ::unlink(g_pending_name);
}

void installWriteCleanupHandlers() {
  for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction current {};
    if (::sigaction(signal_number, nullptr, &current) != 0 || current.sa_handler != SIG_DFL)
      continue;
    struct sigaction action {};
    action.sa_handler = removeAndDie;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    ::sigaction(signal_number, &action, nullptr);
  }
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void checkWritablePath(const std::string& path) {
  if (path.empty()) throw Error("cannot write: empty output path");

  // A missing directory is the common user mistake; name it rather than report mkstemp's ENOENT.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    throw Error(path + ": cannot write: directory " + parent.string() + " does not exist");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(path + ": cannot write: is a directory");
  }
  // rename() would replace a device, FIFO or socket (-o /dev/null, /dev/stdout as root) with a
  // regular file; refuse instead (issue 10).
  const std::filesystem::file_status target = std::filesystem::status(path, ec);
  if (std::filesystem::exists(target) && !std::filesystem::is_regular_file(target)) {
    throw Error(path + ": cannot write: exists and is not a regular file");
  }
  // The temporary is created in the directory: it needs write and search permission there (as
  // mkstemp would find, but before the work rather than after it).
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  if (::access(dir.c_str(), W_OK | X_OK) != 0) fail(path, errno);
}

void writeFileAtomic(const std::string& path, const void* data, size_t size,
                     const ProgressCallback& progress) {
  writeFileAtomicStreamed(
      path, size, [&](const ChunkWriter& write) { write(data, size); }, progress);
}

namespace {

// writeFileAtomicStreamed and writeFileAtomicAt: produce gets the temporary's name and a writer to
// its descriptor, and writes through either.
void writeAtomic(const std::string& path, uint64_t size,
                 const std::function<void(const std::string&, const ChunkWriter&)>& produce,
                 const ProgressCallback& progress) {
  checkWritablePath(path);

  std::string temp_name = path + ".tmp-XXXXXX";
  std::vector<char> temp(temp_name.begin(), temp_name.end());
  temp.push_back('\0');
  const int fd = mkstemp(temp.data());
  if (fd < 0) fail(path, errno);
  temp_name.assign(temp.data());
  const bool tracked = trackPending(temp_name);
  auto untrack = [&] {
    if (tracked) g_pending.store(0);
  };

  // Every exit below this line either renames the temporary over the target or removes it.
  auto abandon = [&](int error_number) {
    ::close(fd);
    ::unlink(temp_name.c_str());
    untrack();
    fail(path, error_number);
  };

  uint64_t written = 0;
  // Large sequential writes; chunked only so that progress can be reported between them.
  constexpr size_t kChunk = size_t{16} << 20;
  auto tell = [&](const char* stage, float done) {
    if (!progress) return;
    progress(stage, done);
  };
  // A failed write() or an exception from produce or progress (which ends the write): nothing
  // of the file is left.
  int write_error = 0;
  const ChunkWriter write = [&](const void* data, size_t n) {
    const char* bytes = static_cast<const char*>(data);
    size_t done = 0;
    while (done < n) {
      tell("writing", size > 0 ? float(double(written) / double(size)) : 0.0f);
      const ssize_t k = ::write(fd, bytes + done, std::min(kChunk, n - done));
      if (k < 0) {
        if (errno == EINTR) continue;
        write_error = errno;
        throw std::runtime_error("write");
      }
      done += static_cast<size_t>(k);
      written += static_cast<uint64_t>(k);
    }
  };
  try {
    produce(temp_name, write);
    tell("syncing", 1.0f);
  } catch (...) {
    if (write_error != 0) abandon(write_error);
    ::close(fd);
    ::unlink(temp_name.c_str());
    untrack();
    throw;
  }
  // mkstemp creates 0600; output files are ordinary user files, so give them the umask's mode.
  if (::fchmod(fd, 0666 & ~processUmask()) != 0) abandon(errno);
  // Without fsync a crash after rename can leave an empty file under the final name.
  if (::fsync(fd) != 0) abandon(errno);
  if (::close(fd) != 0) {
    const int error_number = errno;
    ::unlink(temp_name.c_str());
    untrack();
    fail(path, error_number);
  }
  if (std::rename(temp_name.c_str(), path.c_str()) != 0) {
    const int error_number = errno;
    ::unlink(temp_name.c_str());
    untrack();
    fail(path, error_number);
  }
  untrack();  // a signal between the rename and here unlinks a name that no longer exists
  if (progress) progress("done", 1.0f);
}

}  // namespace

void writeFileAtomicStreamed(const std::string& path, uint64_t size,
                             const std::function<void(const ChunkWriter&)>& produce,
                             const ProgressCallback& progress) {
  writeAtomic(
      path, size, [&](const std::string&, const ChunkWriter& write) { produce(write); }, progress);
}

void writeFileAtomicAt(const std::string& path,
                       const std::function<void(const std::string& temp)>& produce) {
  writeAtomic(path, 0, [&](const std::string& temp, const ChunkWriter&) { produce(temp); }, {});
}

}  // namespace aer
