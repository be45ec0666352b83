// The settings schema checks what it is given: whole-number settings take
// whole numbers only.
#include <gtest/gtest.h>

#include "core/Error.h"
#include "core/SettingsSchema.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

TEST(SettingsSchema, PeelLayersAreAWholeNumberOfSurfaces) {
  const auto* s = findSetting(viewSettingsSchema(), "peel_layers");
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->wholeNumber);
  ViewSettings v;
  s->set(v, parseSetting(*s, "3"));
  EXPECT_EQ(v.peelLayers, 3);
  EXPECT_THROW(parseSetting(*s, "2.5"), Error);
  EXPECT_THROW(parseSetting(*s, "9"), Error);
  EXPECT_FALSE(findSetting(channelSettingsSchema(), "alpha")->wholeNumber);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
