// A tiny tmpfs (64 KiB) for tests of a full disk: real ENOSPC from write(2), which neither
// /dev/full (not a directory) nor a file-size limit (EFBIG) gives. Mounting needs root
// (CI runs as root); elsewhere the test is skipped with the reason.
#pragma once
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

struct TinyTmpfs {
  std::string path;
  bool mounted = false;
  std::string why_not;
  explicit TinyTmpfs(const std::string& size = "64k") {
    std::string templ = (std::filesystem::temp_directory_path() / "crushbox_tmpfs_XXXXXX").string();
    if (!mkdtemp(templ.data())) {
      why_not = std::string("mkdtemp: ") + std::strerror(errno);
      return;
    }
    path = templ;
    const std::string opts = "size=" + size + ",mode=0777";
    if (mount("tmpfs", path.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, opts.c_str()) == 0) mounted = true;
    else why_not = std::string("mount -t tmpfs not permitted here (") + std::strerror(errno) + "; needs root)";
  }
  ~TinyTmpfs() {
    if (mounted) umount2(path.c_str(), MNT_DETACH);
    if (!path.empty()) rmdir(path.c_str());
  }
  std::string operator/(const std::string& name) const { return path + "/" + name; }
  // Names of the files in the mount (a temporary left behind would show here).
  std::string listing() const {
    std::string out;
    for (const auto& e : std::filesystem::directory_iterator(path)) out += e.path().filename().string() + " ";
    return out;
  }
};

#define SKIP_UNLESS_MOUNTED(fs)             \
  do {                                      \
    if (!(fs).mounted) {                    \
      GTEST_SKIP() << (fs).why_not;         \
    }                                       \
  } while (0)
