#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fluxel {

// An 8-bit RGBA picture, rows from top to bottom.
struct Image {
  std::size_t width = 0, height = 0;
  std::vector<std::uint8_t> rgba;

  Image() = default;
  Image(std::size_t w, std::size_t h) : width(w), height(h), rgba(w * h * 4, 0) {}
  std::uint8_t* pixel(std::size_t x, std::size_t y) { return &rgba[(y * width + x) * 4]; }
  const std::uint8_t* pixel(std::size_t x, std::size_t y) const {
    return &rgba[(y * width + x) * 4];
  }
};

}  // namespace fluxel
