#include "limbus/io/limits.h"

#include <fstream>
#include <vector>

#include "limbus/common/errors.h"

namespace limbus {

std::string ReadTextFile(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": is a folder, not a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the " + what);
  // Read in blocks up to the limit: a device or a pipe has no size to ask for.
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
