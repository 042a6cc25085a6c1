// Replays files (a committed corpus, or crash files) through a fuzz entry without libFuzzer:
//   fuzz_replay TARGET [--verbose] [--max-seconds S] FILE_OR_FOLDER...
// Exit 0 if every input was accepted or refused with an InputError within S seconds (default
// 5), as its name says (seed-*, ok-*: accepted; bad-*, regression-*: refused; others: either),
// 1 otherwise; a crash ends the process, and the input named last on stderr is the culprit. --verbose prints each input's outcome (the message).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/entries.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_replay scene|profile|gmsh [--verbose] [--max-seconds S] "
                         "FILE_OR_FOLDER...\n");
    return 2;
  }
  const hpmseis::fuzz::Entry entry = hpmseis::fuzz::entry(argv[1]);
  if (!entry) {
    std::fprintf(stderr, "fuzz_replay: unknown target '%s'\n", argv[1]);
    return 2;
  }
  bool verbose = false;
  double max_seconds = 5.0;
  std::vector<fs::path> files;
  for (int k = 2; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--verbose") {
      verbose = true;
    } else if (a == "--max-seconds" && k + 1 < argc) {
      max_seconds = std::atof(argv[++k]);
    } else if (fs::is_directory(a)) {
      std::vector<fs::path> in_dir;
      for (const auto& e : fs::directory_iterator(a))
        if (e.is_regular_file()) in_dir.push_back(e.path());
      std::sort(in_dir.begin(), in_dir.end());
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else if (fs::is_regular_file(a)) {
      files.emplace_back(a);
    } else {
      std::fprintf(stderr, "fuzz_replay: '%s' is neither a file nor a folder\n", a.c_str());
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "fuzz_replay: no inputs\n");
    return 1;
  }
  int findings = 0, accepted = 0;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!verbose) std::fprintf(stderr, "%s\r", f.filename().c_str());  // the culprit of a crash
    const auto t0 = std::chrono::steady_clock::now();
    // The corpus names its hand-made files: seed-* and ok-* must be accepted, bad-* and
    // regression-* refused; libFuzzer's (hash names) may go either way.
    const std::string name = f.filename().string();
    auto named = [&](const char* prefix) { return name.rfind(prefix, 0) == 0; };
    try {
      const auto o = entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      accepted += o.accepted;
      if (verbose)
        std::printf("%s\t%s\n", f.string().c_str(), o.accepted ? "accepted" : o.message.c_str());
      if (!o.accepted && (named("seed-") || named("ok-"))) {
        ++findings;
        std::printf("FINDING %s: a valid input is refused: %s\n", f.string().c_str(), o.message.c_str());
      } else if (o.accepted && (named("bad-") || named("regression-"))) {
        ++findings;
        std::printf("FINDING %s: a bad input is accepted\n", f.string().c_str());
      }
    } catch (const std::exception& e) {
      ++findings;
      std::printf("FINDING %s: uncaught %s\n", f.string().c_str(), e.what());
    } catch (...) {
      ++findings;
      std::printf("FINDING %s: uncaught exception of unknown type\n", f.string().c_str());
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > max_seconds) {
      ++findings;
      std::printf("FINDING %s: took %.1f s (limit %.1f s)\n", f.string().c_str(), s, max_seconds);
    }
  }
  std::printf("%s: %zu inputs, %d accepted, %d findings\n", argv[1], files.size(), accepted,
              findings);
  return findings == 0 ? 0 : 1;
}
