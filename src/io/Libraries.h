#pragma once

#include <string>
#include <vector>

namespace fluxel {

// A library the readers and writers are built on, as the About box lists it.
struct LibraryInfo {
  std::string name, version, licence;
};

// The file-format and support libraries of this build, with the versions
// they report at run time where they can.
std::vector<LibraryInfo> ioLibraries();

}  // namespace fluxel
