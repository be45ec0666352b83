// Camera angles and the trackball: angles and matrices convert both ways,
// and a drag turns the volume about a screen axis whatever its orientation.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "render/RayGeometry.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

void expectSameRotation(const glm::mat4& a, const glm::mat4& b) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      EXPECT_NEAR(a[c][r], b[c][r], 1e-5f) << "element " << c << "," << r;
}

TEST(Camera, AnglesAndRotationsConvertBothWays) {
  for (const glm::vec3 angles :
       {glm::vec3(0, 0, 0), glm::vec3(25, -35, 10), glm::vec3(170, 80, -120), glm::vec3(-60, 90, 0),
        glm::vec3(30, -90, 45)}) {
    const glm::mat4 r = cameraRotation(angles);
    const glm::vec3 back = rotationAngles(r);
    EXPECT_GE(back.y, -90.0f);
    EXPECT_LE(back.y, 90.0f);
    expectSameRotation(cameraRotation(back), r);
  }
}

TEST(Camera, TrackballTurnsAboutTheScreenAxisAcrossTheDrag) {
  // From the start, a drag to the right turns about the vertical: the y angle.
  const glm::vec3 right = trackballRotation({0, 0, 0}, 40, 0, 30);
  EXPECT_NEAR(right.x, 0.0f, 1e-4f);
  EXPECT_NEAR(right.y, 30.0f, 1e-4f);
  EXPECT_NEAR(right.z, 0.0f, 1e-4f);
  // Tilted 90° about x, a horizontal drag still turns about the screen's
  // vertical (not the volume's own y axis, which now points at the viewer).
  const glm::vec3 tilted(90, 0, 0);
  const glm::mat4 expected = glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), glm::vec3(0, 1, 0)) *
                             cameraRotation(tilted);
  expectSameRotation(cameraRotation(trackballRotation(tilted, 40, 0, 30)), expected);
  // A diagonal drag turns about the diagonal axis across it.
  const glm::mat4 diagonal =
      glm::rotate(glm::mat4(1.0f), glm::radians(20.0f), glm::normalize(glm::vec3(1, 1, 0))) *
      cameraRotation(tilted);
  expectSameRotation(cameraRotation(trackballRotation(tilted, 5, 5, 20)), diagonal);
  // No movement, no turn.
  EXPECT_EQ(trackballRotation(tilted, 0, 0, 0), tilted);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
