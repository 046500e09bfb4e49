#include "limbus/io/output_files.h"

#include <fstream>
#include <system_error>

#include <unistd.h>

#include "limbus/common/errors.h"

namespace limbus {

bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec)) {
    const bool same = std::filesystem::equivalent(a, b, ec);
    if (!ec) return same;
  }
  const auto ca = std::filesystem::weakly_canonical(std::filesystem::absolute(a), ec);
  const auto cb = std::filesystem::weakly_canonical(std::filesystem::absolute(b), ec);
  return ca == cb;
}

namespace {

void RefuseSameAsInput(const NamedPath& out, const std::vector<NamedPath>& inputs) {
  for (const auto& in : inputs)
    if (!in.path.empty() && SameFile(out.path, in.path))
      throw InputError(out.what + " " + out.path.string() + " is the same file as the input " + in.what + " " +
                       in.path.string() + ": choose another output name (limbus never overwrites its inputs)");
}

}  // namespace

void OutputFiles::CheckAgainst(const std::vector<NamedPath>& inputs) const {
  for (const auto& e : entries_) RefuseSameAsInput(e.output, inputs);
}

OutputFiles::OutputFiles(std::vector<NamedPath> outputs, const std::vector<NamedPath>& inputs) {
  for (auto& out : outputs) {
    if (out.path.empty()) continue;
    RefuseSameAsInput(out, inputs);
    for (const auto& e : entries_)
      if (SameFile(out.path, e.output.path))
        throw InputError(out.what + " and " + e.output.what + " name the same file " + out.path.string() +
                         ": give each output its own name");
    const std::filesystem::path folder = out.path.parent_path().empty() ? "." : out.path.parent_path();
    std::error_code ec;
    if (std::filesystem::is_directory(out.path, ec))
      throw InputError(out.what + " " + out.path.string() + " is a folder: name a file");
    if (!std::filesystem::is_directory(folder, ec))
      throw InputError(out.what + " " + out.path.string() + ": the folder " + folder.string() + " does not exist");
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on one long "." + ... chain.
    std::string staged = ".";
    staged += out.path.stem().string();
    staged += ".limbus-";
    staged += std::to_string(::getpid());
    staged += '-';
    staged += std::to_string(entries_.size());
    staged += out.path.extension().string();
    entries_.push_back({out, out.path.parent_path() / staged});
  }
}

OutputFiles::~OutputFiles() {
  if (committed_) return;
  for (const auto& e : entries_) {
    std::error_code ec;
    std::filesystem::remove(e.staging, ec);
  }
}

std::filesystem::path OutputFiles::Staging(const std::filesystem::path& path) const {
  for (const auto& e : entries_)
    if (e.output.path == path) return e.staging;
  throw std::logic_error("OutputFiles: " + path.string() + " was not declared as an output");
}

void OutputFiles::WriteText(const std::filesystem::path& path, const std::string& text, const std::string& what) const {
  const std::filesystem::path staging = Staging(path);
  std::ofstream out(staging, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot write the " + what);
  out << text;
  out.close();
  if (!out) throw InputError(path.string() + ": writing the " + what + " failed");
}

void OutputFiles::Commit() {
  for (const auto& e : entries_) {  // nothing is renamed unless everything can be
    std::error_code ec;
    if (std::filesystem::exists(e.staging, ec) && std::filesystem::is_directory(e.output.path, ec))
      throw InputError(e.output.what + " " + e.output.path.string() + " is a folder now: nothing was written");
  }
  for (const auto& e : entries_) {
    std::error_code ec;
    if (!std::filesystem::exists(e.staging, ec)) continue;
    std::filesystem::rename(e.staging, e.output.path, ec);
    if (ec)
      throw InputError(e.output.path.string() + ": cannot rename the finished " + e.output.what +
                       " into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace limbus
