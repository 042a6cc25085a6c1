#pragma once
// Output paths checked before anything is written: a directory or file that cannot be written
// is bad input (exit status 2), found before the work starts, not a failed run.
#include <string>

namespace hpmseis::app {

/// Refuses (InputError, naming `option`) an output directory that cannot be written: a file of
/// that name, a directory without write permission, a read-only file system, or (if it does
/// not exist yet) a nearest existing parent that is a file or cannot be written. Writes nothing.
void check_output_directory(const std::string& dir, const std::string& option);

/// Refuses (InputError, naming `option`) an output file that cannot be written: a directory of
/// that name, a parent directory that does not exist or cannot be written. Writes nothing.
void check_output_file(const std::string& path, const std::string& option);

/// check_output_directory, then creates `dir` (and parents); InputError if it cannot.
void create_output_directory(const std::string& dir, const std::string& option = "--out");

}  // namespace hpmseis::app
