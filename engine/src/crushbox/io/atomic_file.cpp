#include "crushbox/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace crushbox {

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), tmp_(path_ + ".tmp-" + std::to_string(static_cast<long>(getpid()))) {
  // O_TRUNC, not O_EXCL: a temporary of this pid can only be left by an earlier process
  // of the same pid that was killed.
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int err = errno;
    throw std::runtime_error(path_ + ": cannot create the temporary " + tmp_ + ": " + std::strerror(err));
  }
}

AtomicFile::AtomicFile(AtomicFile&& o) noexcept : path_(std::move(o.path_)), tmp_(std::move(o.tmp_)), fd_(o.fd_) {
  o.fd_ = -1;
  o.tmp_.clear();
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
}

void AtomicFile::fail(const std::string& what, int err) {
  const std::string tmp = tmp_;
  discard();
  throw std::runtime_error(path_ + ": " + what + " (temporary " + tmp + "): " + std::strerror(err));
}

void AtomicFile::commit(const void* data, std::size_t size) {
  if (fd_ < 0) throw std::runtime_error(path_ + ": commit() without an open temporary");
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot write", n < 0 ? errno : ENOSPC);  // write() returns 0 only when nothing fits
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  // A full disk can surface only here (delayed allocation, network file systems).
  if (::fsync(fd_) != 0) fail("cannot write", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot write", errno);
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot rename the temporary into place", errno);
  tmp_.clear();
}

void write_text_atomic(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.commit(text.data(), text.size());
}

}  // namespace crushbox
