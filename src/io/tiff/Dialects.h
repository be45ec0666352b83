#pragma once

#include "io/tiff/TiffLayout.h"
#include "io/tiff/TiffPage.h"

// Each TIFF dialect turns its metadata into a TiffLayout. The first page is
// current when they are called.
namespace fluxel::tiff {

bool isImageJ(const PageInfo& first);
TiffLayout imageJLayout(TiffFile& file, const PageInfo& first);

bool isOme(const PageInfo& first);
TiffLayout omeLayout(TiffFile& file, const PageInfo& first);

bool isLsm(TiffFile& file);
TiffLayout lsmLayout(TiffFile& file, const PageInfo& first);

// Plain stacks: every full-resolution page is a z plane, samples are channels.
TiffLayout plainLayout(TiffFile& file, const PageInfo& first);

}  // namespace fluxel::tiff
