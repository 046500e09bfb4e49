#include "limbus/io/limits.h"

#include <fstream>
#include <vector>

#include "limbus/common/errors.h"

namespace limbus {

void RequireRegularFile(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || status.type() == std::filesystem::file_type::not_found) return;  // the open says what is wrong
  if (status.type() == std::filesystem::file_type::directory)
    throw InputError(path.string() + ": is a folder, not a " + what);
  if (status.type() != std::filesystem::file_type::regular)
    throw InputError(path.string() + ": the " + what +
                     " is not a regular file (a FIFO, device or socket): limbus reads regular files only");
}

std::string ReadTextFile(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes) {
  RequireRegularFile(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the " + what);
  // Read in blocks up to the limit, whatever size the file says it has.
  std::string text;
  std::vector<char> block(1 << 16);
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    text.append(block.data(), static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw InputError(path.string() + ": the " + what + " is larger than " + std::to_string(max_bytes >> 20) +
                       " MiB, the limit for a limbus JSON file (is it the right file?)");
  }
  return text;
}

}  // namespace limbus
