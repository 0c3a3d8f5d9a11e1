// Helpers for the end-to-end tests of `crushbox prepare` / `crushbox shear`.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace shear_test {

namespace fs = std::filesystem;

inline std::string source(const std::string& rel) { return std::string(CRUSHBOX_SOURCE_DIR) + "/" + rel; }
inline std::string fixture(const std::string& name) { return std::string(SHEAR_FIXTURE_DIR) + "/" + name; }

// Runs the built crushbox; returns its exit status. Output goes to `log`.
inline int run_crushbox(const std::string& args, const std::string& log) {
  const std::string cmd = std::string("OMP_WAIT_POLICY=PASSIVE '") + CRUSHBOX_EXE + "' " + args + " >'" + log + "' 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace shear_test
