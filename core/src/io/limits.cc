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

std::vector<unsigned char> ReadBinaryFile(const std::filesystem::path& path, const std::string& what,
                                          std::uintmax_t max_bytes) {
  const std::string source = path.string();
  RequireRegularFile(path, what);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(source + ": cannot open the file (" + ec.message() + ")");
  if (size > max_bytes)
    throw InputError(source + ": the " + what + " is " + std::to_string(size >> 20) + " MiB, larger than any (limit " +
                     std::to_string(max_bytes >> 20) + " MiB)");
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (!in) throw InputError(source + ": cannot read the file");
  return bytes;
}

}  // namespace limbus
