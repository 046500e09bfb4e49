#include "io/bzip2.h"

#include <algorithm>

#include <bzlib.h>

#include "limbus/common/errors.h"
#include "limbus/io/limits.h"

namespace limbus::internal {
namespace {

// One bzip2 stream from `s`; returns BZ_STREAM_END when it ended cleanly.
int Bunzip2Stream(bz_stream* s, std::vector<unsigned char>* out, std::size_t limit) {
  if (BZ2_bzDecompressInit(s, 0, 0) != BZ_OK) return BZ_CONFIG_ERROR;
  int rc = BZ_OK;
  std::vector<char> chunk(1 << 20);
  while (rc == BZ_OK) {
    s->next_out = chunk.data();
    s->avail_out = static_cast<unsigned>(chunk.size());
    rc = BZ2_bzDecompress(s);
    const std::size_t produced = chunk.size() - s->avail_out;
    if (out->size() + produced > limit) {  // the next chunk would pass the limit: stop before growing past it
      rc = BZ_MEM_ERROR;
      break;
    }
    if (out->capacity() < out->size() + produced)  // doubling, but never past the limit
      out->reserve(std::min(std::max(2 * out->capacity(), out->size() + produced), limit));
    out->insert(out->end(), chunk.data(), chunk.data() + produced);
    if (rc == BZ_OK && s->avail_in == 0 && s->avail_out != 0) rc = BZ_UNEXPECTED_EOF;
  }
  BZ2_bzDecompressEnd(s);
  return rc;
}

}  // namespace

std::vector<unsigned char> Bunzip2(const std::vector<unsigned char>& in, const std::string& source, std::size_t limit) {
  std::vector<unsigned char> out;
  bz_stream s{};
  s.next_in = reinterpret_cast<char*>(const_cast<unsigned char*>(in.data()));
  s.avail_in = static_cast<unsigned>(in.size());
  do {
    const int rc = Bunzip2Stream(&s, &out, limit);
    if (rc != BZ_STREAM_END)
      throw InputError(source + ": bzip2 data are " +
                       (rc == BZ_MEM_ERROR
                            ? "more than " + std::to_string(limit) + " bytes decompressed (the limit for this file)"
                            : std::string("truncated or corrupt (bzip2 error ") + std::to_string(rc) + ")"));
  } while (s.avail_in >= 3 && s.next_in[0] == 'B' && s.next_in[1] == 'Z' && s.next_in[2] == 'h');
  return out;
}

std::vector<unsigned char> Bunzip2Head(const std::vector<unsigned char>& in, std::size_t n) {
  std::vector<unsigned char> out(n);
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) return {};
  s.next_in = reinterpret_cast<char*>(const_cast<unsigned char*>(in.data()));
  s.avail_in = static_cast<unsigned>(in.size());
  s.next_out = reinterpret_cast<char*>(out.data());
  s.avail_out = static_cast<unsigned>(n);
  int rc = BZ_OK;
  while (rc == BZ_OK && s.avail_out > 0 && s.avail_in > 0) rc = BZ2_bzDecompress(&s);
  out.resize(n - s.avail_out);
  BZ2_bzDecompressEnd(&s);
  return out;
}

}  // namespace limbus::internal
