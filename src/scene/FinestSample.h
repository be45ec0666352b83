#pragma once

// The finest voxels of a pyramid opened at a coarser level, sampled: what a
// channel's starting look is measured on, so that a pyramid starts with the
// looks its finest level would get. A coarser level's voxels are means of
// the finest's: the noise floor is lower, thin bright structures are spread
// and dimmed, and the auto levels and opacities measured on them differ
// (the 512 × 512 × 160 sample's fibres, at level 3: opacity 0.41 against
// 0.09 at level 0).
#include <cstddef>
#include <optional>

#include "core/Dataset.h"

namespace fluxel {

// Up to 27 bricks of the finest level of the pyramid `level` was read
// from (Dataset::finestSpacing set), on a 3 × 3 × 3 grid over it, the middle
// first, as many as `budget` bytes hold (all of the channels of each; at
// least one brick): each channel's voxels one after the other in a volume of
// one row, with the channels' names and colours. nullopt for data at their
// own finest, a source that is not read brick by brick, or a brick that
// cannot be read (the looks then come from the level itself).
std::optional<Dataset> finestSample(const Dataset& level, std::size_t frame = 0,
                                    std::size_t budget = std::size_t{64} << 20);

}  // namespace fluxel
