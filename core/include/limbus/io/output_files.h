// limbus/io/output_files.h -- outputs that never destroy inputs and are never half written.
//
// A command names its inputs and outputs once, before any work:
// OutputFiles refuses (InputError, naming both options) an output that is the
// same file as an input or as another output -- the same file, not just the
// same string: a hard link, a symlink or "./x" and "x" are caught. Each
// output is then written to a temporary name beside it (same folder, so the
// final rename is atomic on POSIX file systems, same extension, so writers
// that choose the format by extension still work) and Commit() renames them
// all. Without Commit() (an error, an exception) the destructor removes the
// temporary files: a failed command leaves no partial result, and a report
// never names a file that was not written.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace limbus {

struct NamedPath {
  std::string what;  // how the user named it: "--report", "image", ...
  std::filesystem::path path;
};

class OutputFiles {
 public:
  // Empty paths are ignored (an output not asked for). InputError for an
  // output equal to an input or to another output, or in a folder that does not exist.
  OutputFiles(std::vector<NamedPath> outputs, const std::vector<NamedPath>& inputs);
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  // The same check against inputs found only while reading (a SEVIRI prologue
  // found beside the segments): call it before writing.
  void CheckAgainst(const std::vector<NamedPath>& inputs) const;
  // Where to write the output whose final path is `path` (one of the outputs).
  std::filesystem::path Staging(const std::filesystem::path& path) const;
  // Writes text to an output's staging file; InputError naming the output otherwise.
  void WriteText(const std::filesystem::path& path, const std::string& text, const std::string& what) const;
  // Renames every staged output that exists to its final name.
  void Commit();

 private:
  struct Entry {
    NamedPath output;
    std::filesystem::path staging;
  };
  std::vector<Entry> entries_;
  bool committed_ = false;
};

// True when a and b name the same file (equivalent() when both exist, else
// the same weakly canonical path).
bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace limbus
