#pragma once

#include <memory>

#include "io/Reader.h"

// The concrete readers, for the registry. Each lives in its own folder.
namespace fluxel {

std::unique_ptr<Reader> makeTiffReader();
std::unique_ptr<Reader> makePlaneSequenceReader();
std::unique_ptr<Reader> makeNrrdReader();
std::unique_ptr<Reader> makeCziReader();
std::unique_ptr<Reader> makeLifReader();
std::unique_ptr<Reader> makeNd2Reader();
std::unique_ptr<Reader> makeZarrReader();

}  // namespace fluxel
