#include "io/Codecs.h"

#include <blosc.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <climits>
#include <string>

#include "core/Error.h"

namespace fluxel {

double maxExpansion(Codec codec) {
  switch (codec) {
    case Codec::Zlib:
    case Codec::Gzip:
      return 1032.0;
    case Codec::Zstd:
      return 32768.0;
    case Codec::Blosc:
      return 65536.0;  // bounded by the header's own sizes, checked below
  }
  return 0.0;
}

namespace {

[[noreturn]] void corrupt(const std::filesystem::path& file, std::string_view what,
                          const std::string& why) {
  throw Error(ErrorCode::Corrupt, file, std::string(what) + ": " + why);
}

void inflateAll(std::span<const std::byte> in, std::span<std::byte> out, int windowBits,
                const std::filesystem::path& file, std::string_view what) {
  z_stream z{};
  if (inflateInit2(&z, windowBits) != Z_OK)
    corrupt(file, what, "the zlib decoder did not start");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data()));
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  // zlib counts in 32 bits: larger blocks go in pieces.
  std::size_t inLeft = in.size(), outLeft = out.size();
  int status = Z_OK;
  do {
    if (z.avail_in == 0 && inLeft > 0) {
      z.avail_in = static_cast<uInt>(std::min<std::size_t>(inLeft, UINT_MAX));
      inLeft -= z.avail_in;
    }
    if (z.avail_out == 0 && outLeft > 0) {
      z.avail_out = static_cast<uInt>(std::min<std::size_t>(outLeft, UINT_MAX));
      outLeft -= z.avail_out;
    }
    status = inflate(&z, Z_NO_FLUSH);
  } while (status == Z_OK);
  const std::size_t decoded = out.size() - outLeft - z.avail_out;
  inflateEnd(&z);
  if (status != Z_STREAM_END) {
    corrupt(file, what,
            decoded == out.size()
                ? "the compressed data hold more than the " + std::to_string(out.size()) +
                      " bytes declared"
                : "the compressed data are damaged or end early (" + std::to_string(decoded) +
                      " of " + std::to_string(out.size()) + " bytes decoded)");
  }
  if (decoded != out.size()) {
    corrupt(file, what,
            "the compressed data hold " + std::to_string(decoded) + " bytes, not the " +
                std::to_string(out.size()) + " declared");
  }
}

}  // namespace

void decompress(Codec codec, std::span<const std::byte> in, std::span<std::byte> out,
                const std::filesystem::path& file, std::string_view what) {
  if (static_cast<double>(out.size()) > static_cast<double>(in.size()) * maxExpansion(codec) + 64) {
    corrupt(file, what,
            std::to_string(in.size()) + " compressed bytes cannot hold the " +
                std::to_string(out.size()) + " bytes declared");
  }
  switch (codec) {
    case Codec::Zstd: {
      const unsigned long long declared = ZSTD_getFrameContentSize(in.data(), in.size());
      if (declared == ZSTD_CONTENTSIZE_ERROR)
        corrupt(file, what, "not a zstd frame");
      if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared > out.size())
        corrupt(file, what,
                "the zstd frame holds " + std::to_string(declared) + " bytes, not the " +
                    std::to_string(out.size()) + " declared");
      const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
      if (ZSTD_isError(n))
        corrupt(file, what, std::string("zstd: ") + ZSTD_getErrorName(n));
      if (n != out.size())
        corrupt(file, what,
                "the zstd data hold " + std::to_string(n) + " bytes, not the " +
                    std::to_string(out.size()) + " declared");
      return;
    }
    case Codec::Zlib:
      inflateAll(in, out, 15, file, what);
      return;
    case Codec::Gzip:
      inflateAll(in, out, 15 + 16, file, what);
      return;
    case Codec::Blosc: {
      if (in.size() < BLOSC_MIN_HEADER_LENGTH)
        corrupt(file, what, "too short for a Blosc header");
      std::size_t nbytes = 0, cbytes = 0, blocksize = 0;
      blosc_cbuffer_sizes(in.data(), &nbytes, &cbytes, &blocksize);
      if (cbytes > in.size())
        corrupt(file, what,
                "the Blosc header says " + std::to_string(cbytes) + " compressed bytes, but " +
                    std::to_string(in.size()) + " are there");
      if (nbytes != out.size())
        corrupt(file, what,
                "the Blosc chunk holds " + std::to_string(nbytes) + " bytes, not the " +
                    std::to_string(out.size()) + " declared");
      const int n = blosc_decompress_ctx(in.data(), out.data(), out.size(), 1);
      if (n < 0 || static_cast<std::size_t>(n) != out.size())
        corrupt(file, what, "the Blosc data are damaged");
      return;
    }
  }
}

std::vector<std::byte> compress(Codec codec, std::span<const std::byte> in, int level,
                                std::size_t typeSize) {
  std::vector<std::byte> out;
  switch (codec) {
    case Codec::Zstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
      if (ZSTD_isError(n))
        throw Error(ErrorCode::WriteFailed, std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return out;
    }
    case Codec::Zlib: {
      uLongf n = compressBound(static_cast<uLong>(in.size()));
      out.resize(n);
      if (in.size() > UINT_MAX || compress2(reinterpret_cast<Bytef*>(out.data()), &n,
                                            reinterpret_cast<const Bytef*>(in.data()),
                                            static_cast<uLong>(in.size()), level) != Z_OK)
        throw Error(ErrorCode::WriteFailed, "zlib could not compress a block");
      out.resize(n);
      return out;
    }
    case Codec::Blosc: {
      if (in.size() > static_cast<std::size_t>(BLOSC_MAX_BUFFERSIZE))
        throw Error(ErrorCode::InvalidArgument, "a Blosc block holds at most 2 GiB");
      out.resize(in.size() + BLOSC_MAX_OVERHEAD);
      const int n = blosc_compress_ctx(level, BLOSC_SHUFFLE, typeSize, in.size(), in.data(),
                                       out.data(), out.size(), "zstd", 0, 1);
      if (n <= 0)
        throw Error(ErrorCode::WriteFailed, "Blosc could not compress a block (is zstd built in?)");
      out.resize(static_cast<std::size_t>(n));
      return out;
    }
    case Codec::Gzip:
      break;
  }
  throw Error(ErrorCode::Unsupported, "gzip blocks are read, not written");
}

}  // namespace fluxel
