// Errors print whatever a damaged file held: their text is always UTF-8.
#include <gtest/gtest.h>

#include <string>

#include "core/Error.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

TEST(Error, MessagesAreValidUtf8WhateverTheFileHeld) {
  const std::string damaged = std::string("name \x92 and \xC3") + "\xA9 and \xE2\x82 end";
  const Error e(ErrorCode::Corrupt, "/data/scan.czi", damaged);
  // The stray byte and the cut sequence become U+FFFD; é stays.
  EXPECT_EQ(e.reason(), "name \xEF\xBF\xBD and \xC3\xA9 and \xEF\xBF\xBD\xEF\xBF\xBD end");
  EXPECT_EQ(std::string(e.what()), "/data/scan.czi: " + e.reason());
  // Overlong forms and surrogates are not UTF-8 either.
  EXPECT_EQ(Error(ErrorCode::Corrupt, "\xC0\xAF|\xED\xA0\x80").reason(),
            "\xEF\xBF\xBD\xEF\xBF\xBD|\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD");
  EXPECT_EQ(Error(ErrorCode::Corrupt, "µm and λ 550 nm").reason(), "µm and λ 550 nm");
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
