#include "io/tiff/TiffStructure.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <string>
#include <system_error>
#include <vector>

namespace fluxel::tiff {

namespace {

// Bytes of one value of a TIFF field type; 0 for types we do not know (their
// data are not checked).
std::uint64_t typeSize(std::uint16_t type) {
  switch (type) {
    case 1:  // BYTE
    case 2:  // ASCII
    case 6:  // SBYTE
    case 7:  // UNDEFINED
      return 1;
    case 3:  // SHORT
    case 8:  // SSHORT
      return 2;
    case 4:   // LONG
    case 9:   // SLONG
    case 11:  // FLOAT
    case 13:  // IFD
      return 4;
    case 5:   // RATIONAL
    case 10:  // SRATIONAL
    case 12:  // DOUBLE
    case 16:  // LONG8
    case 17:  // SLONG8
    case 18:  // IFD8
      return 8;
    default:
      return 0;
  }
}

std::string sizeText(std::uint64_t size) {
  return "the end of the file (" + std::to_string(size) + " bytes)";
}

// "lies past" when it starts beyond the end, "runs past" when it starts
// inside and ends beyond.
std::string pastEnd(std::uint64_t offset, std::uint64_t fileSize) {
  return (offset >= fileSize ? " lies past " : " runs past ") + sizeText(fileSize);
}

class Walker {
 public:
  Walker(const std::filesystem::path& path, std::uint64_t size)
      : path_(path), in_(path, std::ios::binary), size_(size) {}

  bool readAt(std::uint64_t offset, void* out, std::size_t bytes) {
    if (offset > size_ || bytes > size_ - offset)
      return false;
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(bytes));
    return static_cast<std::size_t>(in_.gcount()) == bytes;
  }
  std::uint64_t value(const unsigned char* p, std::size_t bytes) const {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < bytes; ++i) {
      const std::size_t k = little_ ? bytes - 1 - i : i;
      v = (v << 8) | p[k];
    }
    return v;
  }

  TiffStructure scan() {
    TiffStructure result;
    result.fileSize = size_;
    unsigned char head[16] = {};
    if (!readAt(0, head, 8))
      return result;
    little_ = head[0] == 'I';
    big_ = value(head + 2, 2) == 43;
    std::uint64_t next = 0;
    if (big_) {
      if (!readAt(0, head, 16))
        return result;
      next = value(head + 8, 8);
    } else {
      next = value(head + 4, 4);
    }
    std::set<std::uint64_t> seen;
    for (std::size_t page = 0; next != 0; ++page) {
      if (!seen.insert(next).second)
        break;  // a loop of directories: libtiff refuses it in its own words
      bool pixelsInFile = false;
      std::optional<std::string> problem = checkPage(page, next, pixelsInFile);
      if (problem && !result.problem)
        result.problem = std::move(problem);
      else if (problem && !pixelsInFile)
        *result.problem += "; " + *problem;  // the lost description, then where pages end
      if (!pixelsInFile)
        return result;
      // Only other tags' data are lost (a description, colours): the pixels
      // and the next directory are still there.
      result.completePages = page + 1;
      next = nextOffset_;
    }
    return result;
  }

 private:
  struct Entry {
    std::uint16_t tag = 0, type = 0;
    std::uint64_t count = 0;
    std::uint64_t bytes = 0;   // count × type size; 0 for unknown types
    std::uint64_t offset = 0;  // of the data, when they do not fit in the entry
    bool inline_ = false;
    unsigned char raw[8] = {};  // the value field
  };

  std::string pageName(std::size_t page) const { return "page " + std::to_string(page + 1); }

  std::string tagName(std::size_t page, const Entry& e) {
    switch (e.tag) {
      case 270:
        return "the " + descriptionKind(e) + " of " + pageName(page);
      case 273:
        return "the strip offsets of " + pageName(page);
      case 279:
        return "the strip byte counts of " + pageName(page);
      case 324:
        return "the tile offsets of " + pageName(page);
      case 325:
        return "the tile byte counts of " + pageName(page);
      case 50838:
      case 50839:
        return "the ImageJ metadata (channel colours) of " + pageName(page);
      case 34412:
        return "the LSM information of " + pageName(page);
      default:
        return "the data of tag " + std::to_string(e.tag) + " of " + pageName(page);
    }
  }

  // What an ImageDescription holds, from the bytes of it that are left (or,
  // when none are, the file's name).
  std::string descriptionKind(const Entry& e) {
    std::string text(static_cast<std::size_t>(std::min<std::uint64_t>(64, e.bytes)), '\0');
    if (e.offset < size_)
      text.resize(static_cast<std::size_t>(std::min<std::uint64_t>(text.size(), size_ - e.offset)));
    else
      text.clear();
    if (!text.empty() && !readAt(e.offset, text.data(), text.size()))
      text.clear();
    std::string name = path_.filename().string();
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const bool omeName = name.ends_with(".ome.tif") || name.ends_with(".ome.tiff") ||
                         name.ends_with(".ome.tf2") || name.ends_with(".ome.btf");
    if (text.rfind("ImageJ=", 0) == 0)
      return "ImageJ description";
    if (text.find("<?xml") != std::string::npos || text.find("OME") != std::string::npos ||
        (text.empty() && omeName))
      return "OME-XML description";
    return "image description (where OME-TIFF and ImageJ keep their metadata)";
  }

  // The values of an offsets or byte-counts field, which the caller has
  // checked lie in the file.
  std::vector<std::uint64_t> values(const Entry& e) {
    const std::uint64_t width = typeSize(e.type);
    std::vector<std::uint64_t> out;
    if (width != 2 && width != 4 && width != 8)
      return out;
    std::vector<unsigned char> data(static_cast<std::size_t>(e.bytes));
    if (e.inline_)
      std::copy(e.raw, e.raw + data.size(), data.begin());
    else if (!readAt(e.offset, data.data(), data.size()))
      return out;
    out.reserve(static_cast<std::size_t>(e.count));
    for (std::uint64_t i = 0; i < e.count; ++i)
      out.push_back(value(&data[static_cast<std::size_t>(i * width)], width));
    return out;
  }

  // The tags without whose data a page's pixels cannot be read.
  static bool pixelTag(std::uint16_t tag) {
    return tag == 258 || tag == 273 || tag == 279 || tag == 324 || tag == 325 || tag == 339;
  }

  // The first thing of directory `page` at `at` that lies past the end;
  // `pixelsInFile` tells whether its pixels and the offset of the next
  // directory can still be read.
  std::optional<std::string> checkPage(std::size_t page, std::uint64_t at, bool& pixelsInFile) {
    pixelsInFile = false;
    const std::size_t countBytes = big_ ? 8 : 2, entryBytes = big_ ? 20 : 12;
    const std::size_t offsetBytes = big_ ? 8 : 4;
    unsigned char buffer[20] = {};
    if (!readAt(at, buffer, countBytes))
      return pageName(page) + " at offset " + std::to_string(at) + pastEnd(at, size_);
    const std::uint64_t entries = value(buffer, countBytes);
    const std::uint64_t tableBytes = entries * entryBytes + offsetBytes;
    if (entries > size_ || tableBytes > size_ - std::min(size_, at + countBytes)) {
      return "the directory of " + pageName(page) + " (offset " + std::to_string(at) + ", " +
             std::to_string(entries) + " entries)" + pastEnd(at + countBytes, size_) +
             "; the pages from there on are missing";
    }
    std::vector<unsigned char> table(static_cast<std::size_t>(tableBytes));
    readAt(at + countBytes, table.data(), table.size());
    nextOffset_ = value(&table[static_cast<std::size_t>(entries * entryBytes)], offsetBytes);

    std::optional<Entry> offsets, counts;
    std::optional<std::string> lost;  // data of a tag that the pixels do not need
    for (std::uint64_t i = 0; i < entries; ++i) {
      const unsigned char* p = &table[static_cast<std::size_t>(i * entryBytes)];
      Entry e;
      e.tag = static_cast<std::uint16_t>(value(p, 2));
      e.type = static_cast<std::uint16_t>(value(p + 2, 2));
      e.count = value(p + 4, big_ ? 8 : 4);
      const unsigned char* field = p + (big_ ? 12 : 8);
      std::copy(field, field + offsetBytes, e.raw);
      const std::uint64_t width = typeSize(e.type);
      if (width == 0)
        continue;
      std::optional<std::string> problem;
      if (e.count > size_) {  // more values than the file has bytes
        problem = tagName(page, e) + " (" + std::to_string(e.count) +
                  " values) cannot fit in the file (" + std::to_string(size_) + " bytes)";
      } else {
        e.bytes = e.count * width;
        e.inline_ = e.bytes <= offsetBytes;
        if (!e.inline_) {
          e.offset = value(field, offsetBytes);
          if (e.offset > size_ || e.bytes > size_ - e.offset) {
            problem = tagName(page, e) + " (" + std::to_string(e.bytes) + " bytes at offset " +
                      std::to_string(e.offset) + ")" + pastEnd(e.offset, size_);
          }
        }
      }
      if (problem && pixelTag(e.tag))
        return problem;
      if (problem) {
        if (!lost)
          lost = std::move(problem);
        continue;
      }
      if (e.tag == 273 || e.tag == 324)
        offsets = e;
      if (e.tag == 279 || e.tag == 325)
        counts = e;
    }
    if (offsets && counts) {
      const std::vector<std::uint64_t> starts = values(*offsets);
      const std::vector<std::uint64_t> lengths = values(*counts);
      const char* block = offsets->tag == 273 ? "strip" : "tile";
      for (std::size_t k = 0; k < std::min(starts.size(), lengths.size()); ++k) {
        if (starts[k] > size_ || lengths[k] > size_ - starts[k]) {
          return "the pixel data of " + pageName(page) + " (" + block + " " +
                 std::to_string(k + 1) + " of " + std::to_string(starts.size()) + ", " +
                 std::to_string(lengths[k]) + " bytes at offset " + std::to_string(starts[k]) +
                 ")" + pastEnd(starts[k], size_);
        }
      }
    }
    pixelsInFile = true;
    return lost;
  }

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
  bool little_ = true, big_ = false;
  std::uint64_t nextOffset_ = 0;
};

}  // namespace

TiffStructure scanStructure(const std::filesystem::path& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec)
    return {};
  Walker walker(path, size);
  return walker.scan();
}

}  // namespace fluxel::tiff
