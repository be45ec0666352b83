#pragma once

#include <filesystem>

#include "core/Volume.h"

namespace fluxel {

// Writes one volume as a NRRD file (attached header, gzip-compressed data;
// sizes, spacings and the unit of every axis) that teem, 3D Slicer, Fiji and
// fluxel read back exactly. The file appears atomically: a temporary file is
// renamed over the target only once it is complete. Throws Error(WriteFailed)
// naming the file.
void writeNrrd(const Volume& volume, const std::filesystem::path& path);

}  // namespace fluxel
