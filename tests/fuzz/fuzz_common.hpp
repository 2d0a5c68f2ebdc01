#pragma once
// Shared pieces of the fuzz targets. The loaders read paths, as users call them, so
// each target writes its input to a scratch file and calls the real loader on it.
// Bad input must come back as capbench::InputError; anything else that escapes (any
// other exception, a crash, a sanitizer report, a broken invariant) is a finding.
//
// The same sources build two ways: with libFuzzer (CAPBENCH_BUILD_FUZZERS, clang) as
// one fuzzer per target, and in every test build into fuzz_replay, which runs the
// seeds and the saved regressions once under ctest; there CAPBENCH_FUZZ_ENTRY renames
// each entry point so that all targets fit into one executable.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "capbench/worlds/error.hpp"
#include "capbench/worlds/heightfield.hpp"

#ifndef CAPBENCH_FUZZ_ENTRY
#define CAPBENCH_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif

namespace capbench::fuzz {

// A scratch folder per process and target, removed at exit. `links` are
// (name, path relative to the source tree) pairs made as symlinks inside it, so that
// the relative references of seed files (robots/scout2.yaml, ../worlds/...) resolve.
class Scratch {
 public:
  Scratch(const std::string& target, const std::vector<std::pair<std::string, std::string>>& links) {
    namespace fs = std::filesystem;
    root_ = fs::temp_directory_path() / ("capbench-fuzz-" + target + "-" + std::to_string(::getpid()));
    std::error_code ec;
    fs::remove_all(root_, ec);
    fs::create_directories(root_);
    for (const auto& [name, rel] : links) {
      const fs::path link = root_ / name;
      fs::create_directories(link.parent_path());
      fs::create_symlink(fs::path(CAPBENCH_SOURCE_DIR) / rel, link, ec);
    }
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  // Writes the input to `name` inside the scratch folder and returns its path.
  std::string write(const std::string& name, const std::uint8_t* data, std::size_t size) const {
    const std::string p = (root_ / name).string();
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return p;
  }

 private:
  std::filesystem::path root_;
};

// A broken invariant on input the loader accepted: report it the way a crash is.
[[noreturn]] inline void invariant_failed(const char* what) {
  std::fprintf(stderr, "capbench fuzz: invariant broken on accepted input: %s\n", what);
  std::abort();
}

// What every accepted terrain must satisfy: a non-empty grid of finite heights at a
// positive, finite resolution.
inline void check_heightfield(const Heightfield& hf) {
  if (hf.nx() < 1 || hf.ny() < 1) invariant_failed("empty heightfield");
  const double r = hf.geometry().resolution;
  if (!(std::isfinite(r) && r > 0)) invariant_failed("resolution not finite and > 0");
  for (int j = 0; j < hf.ny(); ++j)
    for (int i = 0; i < hf.nx(); ++i)
      if (!std::isfinite(hf.at(i, j))) invariant_failed("a height is not finite");
}

// Runs `load`; an InputError is the expected answer to bad input, so it is swallowed.
template <class F>
int expect_input_error(F&& load) {
  try {
    load();
  } catch (const InputError& e) {
    // The one line the CLI prints must be one line.
    const std::string w = e.what();
    if (w.find('\n') != std::string::npos) {
      std::fprintf(stderr, "capbench fuzz: message: [%s]\n", w.c_str());
      invariant_failed("InputError message spans several lines");
    }
  }
  return 0;
}

}  // namespace capbench::fuzz
