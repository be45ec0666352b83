// The renderers' cache of per-volume copies.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <vector>

#include "render/VolumeCache.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

struct Copy {
  std::vector<const Volume*> from;
  const std::vector<const Volume*>& volumes() const { return from; }
};

TEST(VolumeCache, RebuildsOnChangeAndDropsWhatIsNoLongerDrawn) {
  Volume a = Volume::zeros(VoxelType::UInt8, {2, 2, 2});
  const Volume b = Volume::zeros(VoxelType::UInt8, {2, 2, 2});
  VolumeCache<Copy> cache;
  int made = 0;
  auto make = [&](const std::vector<const Volume*>& v) {
    return [&made, v] {
      ++made;
      return std::make_unique<Copy>(Copy{v});
    };
  };
  cache.get({&a}, 1, make({&a}));
  cache.get({&a}, 2, make({&a}));
  EXPECT_EQ(made, 1);  // kept between frames
  a.markModified();
  cache.get({&a}, 3, make({&a}));
  EXPECT_EQ(made, 2);  // the volume changed
  cache.get({&b}, 4, make({&b}));
  EXPECT_EQ(cache.size(), 2u);

  // Many frames later but just now: kept (another view drew them).
  cache.evict(100);
  EXPECT_EQ(cache.size(), 2u);
  // Without the grace time, only what the last 16 frames drew stays.
  cache.get({&b}, 100, make({&b}));
  cache.evict(100, 16, std::chrono::milliseconds(0));
  EXPECT_EQ(cache.size(), 1u);
  cache.get({&b}, 101, make({&b}));
  EXPECT_EQ(made, 3);  // b's copy was never dropped
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
