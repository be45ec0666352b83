#include "io/ReaderRegistry.h"

#include <array>
#include <fstream>
#include <string>
#include <system_error>

#include "core/Error.h"
#include "io/Readers.h"

namespace fluxel {

ReaderRegistry::ReaderRegistry() {
  readers_.push_back(makeTiffReader());
  readers_.push_back(makeNrrdReader());
  readers_.push_back(makePlaneSequenceReader());
}

const ReaderRegistry& ReaderRegistry::instance() {
  static const ReaderRegistry registry;
  return registry;
}

bool isFilePattern(const std::filesystem::path& path) {
  return path.filename().string().find_first_of("*?") != std::string::npos;
}

const Reader& ReaderRegistry::readerFor(const std::filesystem::path& path) const {
  ProbeInput input{path, false, {}};
  std::array<std::byte, 512> head{};
  std::error_code ec;
  if (!isFilePattern(path)) {
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) {
      throw Error(ErrorCode::NotFound, path, "no such file or folder");
    }
    input.isDirectory = std::filesystem::is_directory(status);
    if (!input.isDirectory) {
      std::ifstream file(path, std::ios::binary);
      if (!file)
        throw Error(ErrorCode::Unreadable, path, "cannot open the file for reading");
      file.read(reinterpret_cast<char*>(head.data()), head.size());
      input.head = std::span<const std::byte>(head.data(), static_cast<std::size_t>(file.gcount()));
      if (input.head.empty())
        throw Error(ErrorCode::Truncated, path, "the file is empty");
    }
  }
  for (const auto& reader : readers_) {
    if (reader->probe(input))
      return *reader;
  }
  throw Error(ErrorCode::UnknownFormat, path,
              input.isDirectory ? "the folder holds no image planes that a reader recognises"
                                : "the content is neither TIFF nor NRRD");
}

Dataset openDataset(const std::filesystem::path& path, const ReadOptions& options) {
  const Reader& reader = ReaderRegistry::instance().readerFor(path);
  Dataset dataset = reader.read(path, options);
  if (dataset.source().empty())
    dataset.setSource(path.string());
  if (dataset.reader().empty())
    dataset.setReader(std::string(reader.name()));
  if (options.spacing) {
    const glm::dvec3& s = *options.spacing;
    if (!(s.x > 0 && s.y > 0 && s.z > 0)) {
      throw Error(ErrorCode::InvalidArgument, path, "voxel spacing must be positive");
    }
    dataset.setSpacing(s, options.unit.value_or(std::string()));
  } else if (options.unit) {
    dataset.setSpacing(dataset.spacing(), *options.unit);
  }
  return dataset;
}

Dataset openChannels(const std::vector<std::filesystem::path>& paths, const ReadOptions& options) {
  if (paths.empty())
    throw Error(ErrorCode::InvalidArgument, "no input files given");
  Dataset dataset = openDataset(paths.front(), options);
  for (std::size_t i = 1; i < paths.size(); ++i) {
    dataset.appendChannels(openDataset(paths[i], options));
  }
  if (paths.size() > 1)
    dataset.setReader(dataset.reader() + "+channels");
  return dataset;
}

}  // namespace fluxel
