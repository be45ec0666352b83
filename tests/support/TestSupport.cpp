#include "support/TestSupport.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>

namespace fluxel::test {

std::filesystem::path sharedData() {
  return FLUXEL_SHARED_DATA;
}
std::filesystem::path sourceDir() {
  return FLUXEL_SOURCE_DIR;
}
std::filesystem::path fluxelBinary() {
  return FLUXEL_BINARY;
}
std::string python() {
  return "/usr/bin/python3";
}

std::filesystem::path scratchDir(const std::string& name) {
  // ctest runs tests in parallel, one process each: a folder shared by two
  // tests would be emptied under the other one, so each test has its own.
  std::filesystem::path dir = std::filesystem::path(FLUXEL_TEST_OUTPUT) / name;
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
    std::string test = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : test) {
      if (c == '/')
        c = '_';
    }
    dir /= test;
  }
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

double coverage(const Image& image) {
  std::size_t shown = 0;
  for (std::size_t p = 0; p < image.width * image.height; ++p) {
    const std::uint8_t* px = image.rgba.data() + 4 * p;
    shown += std::max({px[0], px[1], px[2]}) > 10 ? 1 : 0;
  }
  return static_cast<double>(shown) / static_cast<double>(image.width * image.height);
}

double meanBrightness(const Image& image) {
  double sum = 0;
  for (std::size_t i = 0; i < image.rgba.size(); ++i) {
    if (i % 4 != 3)
      sum += image.rgba[i];
  }
  return sum / (3.0 * static_cast<double>(image.width * image.height));
}

std::filesystem::path emptyConfigDir() {
  const std::filesystem::path dir = std::filesystem::path(FLUXEL_TEST_OUTPUT) / "empty-config";
  std::filesystem::create_directories(dir);
  return dir;
}

std::string readText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeText(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

std::string sourceText(const std::string& relativePath) {
  return readText(sourceDir() / relativePath);
}

std::filesystem::path sharedFixture(
    const std::string& name, const std::string& key,
    const std::function<bool(const std::filesystem::path&)>& generate) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(FLUXEL_TEST_OUTPUT) / "fixtures";
  const fs::path dir = root / (name + "-" + std::to_string(std::hash<std::string>{}(key)));
  if (fs::exists(dir))
    return dir;
  fs::create_directories(root);
  const fs::path temp = root / (name + ".tmp-" + std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(temp);
  fs::create_directories(temp);
  if (!generate(temp)) {
    fs::remove_all(temp);
    return dir;  // the caller's assertions on the missing files report it
  }
  std::error_code ec;
  fs::rename(temp, dir, ec);
  if (ec)
    fs::remove_all(temp);  // another process made it first
  return dir;
}

std::filesystem::path pythonFixture(const std::string& name, const std::string& script) {
  return sharedFixture(name, sourceText(script), [&](const std::filesystem::path& out) {
    std::string output;
    const int status = runCommand(python() + " " + shellQuote((sourceDir() / script).string()) +
                                      " " + shellQuote(out.string()),
                                  &output);
    EXPECT_EQ(status, 0) << output;
    return status == 0;
  });
}

int runCommand(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe)
    return -1;
  std::array<char, 4096> buffer{};
  std::string text;
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    text.append(buffer.data(), n);
  const int status = pclose(pipe);
  if (output)
    *output = std::move(text);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string shellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

int runFluxel(const std::string& args, const std::filesystem::path& config, std::string* output) {
  return runCommand(
      "env -u DISPLAY -u WAYLAND_DISPLAY XDG_CONFIG_HOME=" + shellQuote(config.string()) + " " +
          shellQuote(fluxelBinary().string()) + " " + args,
      output);
}

double signedVolume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) {
    const glm::dvec3 a(m.positions[t[0]]), b(m.positions[t[1]]), c(m.positions[t[2]]);
    v += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return v;
}

}  // namespace fluxel::test
