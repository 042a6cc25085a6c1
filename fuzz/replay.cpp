// Replays files (a committed corpus, or crash files) through a fuzz entry without libFuzzer:
//   fuzz_replay TARGET [--verbose] [--max-cpu-seconds S] FILE_OR_FOLDER...
// Exit 0 if every input was accepted or refused with an InputError, as its name says (seed-*,
// ok-*: accepted; bad-*, regression-*: refused; others: either), each within S seconds of CPU
// time (default 10; the process's own and its children's, e.g. the gmsh parser's child), 1
// otherwise; a crash ends the process, and the input named last on stderr is the culprit.
// CPU time, not wall time, so that a busy machine does not fail the replay; the limit is far
// above the slowest input (printed at the end: 0.16 s on the test machine) so that a slower machine does not
// either, while a hang or a pathological input still fails. --verbose prints each input's
// outcome (the message) and its CPU time.
#include <sys/resource.h>

#include <algorithm>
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

namespace {

/// CPU seconds (user + system) used so far by this process and its waited-for children.
double cpu_seconds() {
  double s = 0.0;
  for (const int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    if (getrusage(who, &u) == 0)
      s += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_replay scene|profile|gmsh [--verbose] [--max-cpu-seconds S] "
                         "FILE_OR_FOLDER...\n");
    return 2;
  }
  const hpmseis::fuzz::Entry entry = hpmseis::fuzz::entry(argv[1]);
  if (!entry) {
    std::fprintf(stderr, "fuzz_replay: unknown target '%s'\n", argv[1]);
    return 2;
  }
  bool verbose = false;
  double max_seconds = 10.0;
  std::vector<fs::path> files;
  for (int k = 2; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--verbose") {
      verbose = true;
    } else if (a == "--max-cpu-seconds" && k + 1 < argc) {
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
  double slowest = 0.0;
  std::string slowest_name;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!verbose) std::fprintf(stderr, "%s\r", f.filename().c_str());  // the culprit of a crash
    const double t0 = cpu_seconds();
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
    const double s = cpu_seconds() - t0;
    if (verbose) std::printf("%s\t%.3f s CPU\n", f.string().c_str(), s);
    if (s > slowest) slowest = s, slowest_name = f.filename().string();
    if (s > max_seconds) {
      ++findings;
      std::printf("FINDING %s: took %.1f s of CPU time (limit %.1f s)\n", f.string().c_str(), s,
                  max_seconds);
    }
  }
  std::printf("%s: %zu inputs, %d accepted, %d findings; slowest %s, %.3f s of CPU time (limit "
              "%.0f s)\n",
              argv[1], files.size(), accepted, findings, slowest_name.c_str(), slowest, max_seconds);
  return findings == 0 ? 0 : 1;
}
