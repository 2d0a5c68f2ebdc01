#pragma once
// A temporary folder for one test, removed afterwards, plus small file helpers.
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

namespace capbench::testing {

class TempDir {
 public:
  TempDir() {
    const auto base = std::filesystem::temp_directory_path();
    for (int k = 0;; ++k) {
      path_ = base / ("capbench-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
      if (std::filesystem::create_directory(path_)) break;
    }
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::filesystem::path path_;
};

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The repository root (for worlds/ and ../shared/data).
inline std::string source_dir() { return CAPBENCH_SOURCE_DIR; }
inline std::string shared_data_dir() { return source_dir() + "/../shared/data"; }

}  // namespace capbench::testing
