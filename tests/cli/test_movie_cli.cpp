// `fluxel movie` through the front door: each frame of a movie is what
// `fluxel render` draws of the project at that frame, pixel for pixel; the
// MP4 reads back in FFmpeg; Ctrl-C leaves no half movie.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/Dataset.h"
#include "io/ImageJWriter.h"
#include "io/PngFile.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

int fluxel(const std::string& args, std::string* log) {
  return test::runFluxel(args, test::emptyConfigDir(), log);
}

std::string q(const fs::path& p) {
  return test::shellQuote(p.string());
}

// A ball that moves along x over `frames` time points, and a still slab:
// two channels, 40 × 36 × 12.
void writeMovingBall(const fs::path& path, std::size_t frames) {
  Dataset d({ChannelInfo{"ball", glm::vec3(0, 1, 0)}, ChannelInfo{"slab", glm::vec3(1, 0, 1)}},
            frames);
  const Extent e{40, 36, 12};
  for (std::size_t t = 0; t < frames; ++t) {
    for (std::size_t c = 0; c < 2; ++c) {
      Volume v = Volume::zeros(VoxelType::UInt8, e);
      auto voxels = v.voxels<std::uint8_t>();
      const double cx = 8.0 + 6.0 * static_cast<double>(t);
      for (std::size_t z = 0; z < e.z; ++z) {
        for (std::size_t y = 0; y < e.y; ++y) {
          for (std::size_t x = 0; x < e.x; ++x) {
            const double dx = double(x) - cx, dy = double(y) - 18.0, dz = double(z) - 6.0;
            const bool in = c == 0 ? dx * dx + dy * dy + 4.0 * dz * dz < 36.0 : (x / 4) % 3 == 0;
            voxels[(z * e.y + y) * e.x + x] = in ? 220 : 0;
          }
        }
      }
      v.setSpacing(glm::dvec3(1.0, 1.0, 2.0));
      v.setUnit("µm");
      d.setVolume(c, t, std::move(v));
    }
  }
  writeImageJHyperstack(d, path);
}

class MovieCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::sharedFixture("cli-movie", test::sourceText("tests/cli/test_movie_cli.cpp"),
                               [](const fs::path& out) {
                                 writeMovingBall(out / "still.tif", 1);
                                 writeMovingBall(out / "series.tif", 5);
                                 return true;
                               });
  }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    out_ = test::scratchDir(std::string("cli-movie-") + info->name());
  }

  // Renders frame k's state with `fluxel render` and compares it with the
  // movie's PNG of frame k: they must be equal byte for byte.
  void expectFrameIsTheRender(const std::string& movieArgs, std::size_t k, const fs::path& pngs) {
    std::string log;
    const fs::path state = out_ / ("frame-" + std::to_string(k) + ".fluxel");
    ASSERT_EQ(
        fluxel("movie " + movieArgs + " --frame-project " + std::to_string(k) + ":" + q(state),
               &log),
        0)
        << log;
    const fs::path rendered = out_ / ("render-" + std::to_string(k) + ".png");
    ASSERT_EQ(fluxel("render " + q(state) + " -o " + q(rendered) +
                         " --width 48 --height 40 --renderer cpu",
                     &log),
              0)
        << log;
    const Image a = readPng(rendered);
    const Image b = readPng(pngs / ("frame-0000" + std::to_string(k) + ".png"));
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    EXPECT_TRUE(a.rgba == b.rgba) << "frame " << k;
  }

  static fs::path dir_;
  fs::path out_;
};
fs::path MovieCli::dir_;

double meanDifference(const Image& a, const Image& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    sum += std::abs(double(a.rgba[i]) - double(b.rgba[i]));
  return sum / static_cast<double>(a.rgba.size());
}

TEST_F(MovieCli, EachFrameOfAnOrbitIsTheRenderOfItsState) {
  const fs::path pngs = out_ / "orbit";
  const std::string args = q(dir_ / "still.tif") +
                           " --seconds 0.5 --fps 10 --width 48 --height 40 --renderer cpu "
                           "--orbit data-y:90 --orbit-timing ease-in-out";
  std::string log;
  ASSERT_EQ(fluxel("movie " + args + " --png-dir " + q(pngs), &log), 0) << log;
  EXPECT_TRUE(fs::exists(pngs / "frame-00004.png"));
  EXPECT_FALSE(fs::exists(pngs / "frame-00005.png"));
  for (std::size_t k : {0u, 2u, 4u})
    expectFrameIsTheRender(args, k, pngs);
  // The view turns: the first and last frames differ.
  EXPECT_GT(meanDifference(readPng(pngs / "frame-00000.png"), readPng(pngs / "frame-00004.png")),
            1.0);
}

TEST_F(MovieCli, EachFrameOfAKeyframeMovieIsTheRenderOfItsState) {
  const fs::path spec = out_ / "keys.json";
  std::ofstream(spec) << R"({"format": "fluxel-movie", "version": 1, "fps": 10, "seconds": 0.6,
    "keys": [
      {"time": 0, "easing": "ease-in", "view": {"camera.zoom": 1, "camera.rotation": [0, 0, 0]},
       "channels": {"1": {"alpha": 0.1, "color": [1, 0, 1]}}},
      {"time": 0.3, "view": {"mode": "layered"}},
      {"time": 0.5, "view": {"camera.zoom": 2, "camera.rotation": [30, 60, 0]},
       "channels": {"1": {"alpha": 0.9, "color": [0, 1, 1]}}}]})";
  const fs::path pngs = out_ / "keys";
  const std::string args =
      q(dir_ / "still.tif") + " --spec " + q(spec) + " --width 48 --height 40 --renderer cpu";
  std::string log;
  ASSERT_EQ(fluxel("movie " + args + " --png-dir " + q(pngs), &log), 0) << log;
  for (std::size_t k : {1u, 3u, 5u})
    expectFrameIsTheRender(args, k, pngs);
  // The state at frame 3 is the interpolated one, mode switched.
  std::ifstream in(out_ / "frame-3.fluxel");
  const nlohmann::json project = nlohmann::json::parse(in);
  EXPECT_EQ(project["views"][0]["mode"], "layered");
  const double zoom = project["views"][0]["camera.zoom"];
  EXPECT_GT(zoom, 1.0);
  EXPECT_LT(zoom, 2.0);
  EXPECT_FALSE(project.contains("movie"));
}

TEST_F(MovieCli, EachFrameOfATimeMovieIsTheRenderOfItsTimePoint) {
  const fs::path pngs = out_ / "time";
  const std::string args = q(dir_ / "series.tif") +
                           " --time --seconds 0.7 --fps 10 --width 48 --height 40 --renderer cpu";
  std::string log;
  // The movie streams the series with room for two time points only; each
  // frame still equals the render of the series read whole.
  ASSERT_EQ(fluxel("movie " + args + " --frame-memory 1 --png-dir " + q(pngs), &log), 0) << log;
  for (std::size_t k : {0u, 3u, 6u})
    expectFrameIsTheRender(args, k, pngs);
  ASSERT_EQ(fluxel("info --json " + q(dir_ / "series.tif"), &log), 0) << log;
  const nlohmann::json info = nlohmann::json::parse(log.substr(log.find('{')));
  EXPECT_EQ(info.value("streamed", false), true);
  EXPECT_EQ(info.value("frames", 0), 5);
  EXPECT_EQ(info.value("bytes", 0), 40 * 36 * 12 * 2 * 5);
  EXPECT_NE(fluxel("movie " + args + " --frame-memory lots -o " + q(out_ / "x.mp4"), &log), 0);
  EXPECT_NE(log.find("--frame-memory lots"), std::string::npos) << log;
  std::ifstream in(out_ / "frame-6.fluxel");
  EXPECT_EQ(nlohmann::json::parse(in)["datasets"][0]["frame"], 4);  // held at the last
  // The ball moves between time points.
  EXPECT_GT(meanDifference(readPng(pngs / "frame-00000.png"), readPng(pngs / "frame-00003.png")),
            0.5);
}

TEST_F(MovieCli, TheMp4HasTheFramesSizeAndRateAskedForAndDecodesToThePngs) {
  const fs::path movie = out_ / "orbit.mp4", pngs = out_ / "pngs";
  std::string log;
  ASSERT_EQ(fluxel("movie " + q(dir_ / "still.tif") + " -o " + q(movie) + " --png-dir " + q(pngs) +
                       " --seconds 1.2 --fps 15 --width 63 --height 41 --renderer cpu --json",
                   &log),
            0)
      << log;
  // One JSON line per frame, then the summary.
  std::istringstream lines(log);
  std::string line, last;
  std::size_t progress = 0;
  while (std::getline(lines, line)) {
    if (line.find("\"frame\"") != std::string::npos)
      ++progress;
    if (!line.empty())
      last = line;
  }
  EXPECT_EQ(progress, 18u);
  const nlohmann::json summary = nlohmann::json::parse(last);
  EXPECT_EQ(summary["frames"], 18);
  EXPECT_GT(summary["render_s"].get<double>(), 0.0);

  ASSERT_EQ(test::runCommand("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                             "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_read_frames:"
                             "format=duration -of json " +
                                 q(movie),
                             &log),
            0)
      << log;
  const nlohmann::json probe = nlohmann::json::parse(log);
  const nlohmann::json& stream = probe["streams"][0];
  EXPECT_EQ(stream["codec_name"], "h264");
  EXPECT_EQ(stream["pix_fmt"], "yuv420p");
  EXPECT_EQ(stream["width"], 64);  // 63 padded to even, not scaled
  EXPECT_EQ(stream["height"], 42);
  EXPECT_EQ(stream["r_frame_rate"], "15/1");
  EXPECT_EQ(stream["nb_read_frames"], "18");
  EXPECT_NEAR(std::stod(probe["format"]["duration"].get<std::string>()), 1.2, 1e-3);

  // Decoded frame 9 against its PNG: a PSNR over RGB of at least 26 dB.
  // 28.2 dB was measured: x264 at CRF 18 keeps the luma, but these frames
  // are tiny and hold stripes of saturated magenta a few pixels wide, which
  // 4:2:0 chroma (one colour per 2 × 2 pixels) blurs. Smooth frames keep
  // 37 dB (tests/io/test_movie_file.cpp).
  const fs::path decoded = out_ / "decoded-9.png";
  ASSERT_EQ(test::runCommand("ffmpeg -v error -y -i " + q(movie) +
                                 " -vf 'select=eq(n\\,9),scale=flags=accurate_rnd+full_chroma_int+"
                                 "bicubic:in_color_matrix=bt601:in_range=tv:out_range=pc,format="
                                 "rgb24' -frames:v 1 " +
                                 q(decoded),
                             &log),
            0)
      << log;
  const Image frame = readPng(decoded), png = readPng(pngs / "frame-00009.png");
  double sum = 0.0;
  for (std::size_t y = 0; y < png.height; ++y) {
    for (std::size_t x = 0; x < png.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double d = double(frame.pixel(x, y)[c]) - double(png.pixel(x, y)[c]);
        sum += d * d;
      }
    }
  }
  const double mse = sum / double(png.width * png.height * 3);
  EXPECT_GT(10.0 * std::log10(255.0 * 255.0 / std::max(mse, 1e-12)), 26.0);
}

TEST_F(MovieCli, CtrlCStopsTheMovieAndLeavesNoPartOfIt) {
  const fs::path movie = out_ / "long.mp4";
  std::string log;
  // Long enough to be interrupted (about a second goes to loading).
  const int status = test::runCommand(
      "timeout --preserve-status -s INT 3 env -u DISPLAY " + q(test::fluxelBinary()) + " movie " +
          q(dir_ / "still.tif") + " -o " + q(movie) +
          " --seconds 120 --fps 30 --width 200 --height 200 --renderer cpu",
      &log);
  EXPECT_EQ(status, 130) << log;
  EXPECT_NE(log.find("cancelled"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(movie));
  for (const auto& entry : fs::directory_iterator(out_))
    EXPECT_EQ(entry.path().filename().string().find("long.mp4"), std::string::npos) << entry.path();
}

TEST_F(MovieCli, ABadSpecNamesItsFileAndThePlace) {
  const fs::path spec = out_ / "bad.json";
  std::ofstream(spec) << R"({"format": "fluxel-movie", "version": 1,
    "keys": [{"time": 0}, {"time": 1, "view": {"camera.zoom": -3}}]})";
  std::string log;
  EXPECT_EQ(
      fluxel("movie " + q(dir_ / "still.tif") + " --spec " + q(spec) + " -o " + q(out_ / "m.mp4"),
             &log),
      1);
  EXPECT_NE(log.find("bad.json: keys[1].view: setting 'camera.zoom'"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out_ / "m.mp4"));
  // A channel the data lack is named too.
  std::ofstream(spec) << R"({"format": "fluxel-movie", "version": 1,
    "keys": [{"time": 0.5, "channels": {"5": {"alpha": 0.5}}}]})";
  EXPECT_EQ(
      fluxel("movie " + q(dir_ / "still.tif") + " --spec " + q(spec) + " -o " + q(out_ / "m.mp4"),
             &log),
      1);
  EXPECT_NE(log.find("sets channel 5"), std::string::npos) << log;
  EXPECT_NE(
      fluxel("movie " + q(dir_ / "still.tif") + " --orbit w:90 -o " + q(out_ / "m.mp4"), &log), 0);
  EXPECT_NE(log.find("--orbit w:90"), std::string::npos) << log;
}

TEST_F(MovieCli, TheMovieIsSavedInTheProjectAndMadeFromIt) {
  const fs::path project = out_ / "p.fluxel", spec = out_ / "spec.json";
  std::string log;
  ASSERT_EQ(fluxel("movie " + q(dir_ / "still.tif") +
                       " --orbit x:45 --seconds 0.3 --fps 10 --width 48 --height 40 "
                       "--save-project " +
                       q(project) + " --save-spec " + q(spec),
                   &log),
            0)
      << log;
  std::ifstream in(project);
  const nlohmann::json p = nlohmann::json::parse(in);
  EXPECT_EQ(p["movie"]["orbit"]["axis"], "x");
  EXPECT_EQ(p["movie"]["orbit"]["degrees"], 45.0);
  // The project's movie is the one made when no spec is given.
  const fs::path a = out_ / "a", b = out_ / "b";
  ASSERT_EQ(fluxel("movie " + q(project) + " --png-dir " + q(a) + " --renderer cpu", &log), 0)
      << log;
  ASSERT_EQ(fluxel("movie " + q(dir_ / "still.tif") + " --spec " + q(spec) + " --png-dir " + q(b) +
                       " --renderer cpu",
                   &log),
            0)
      << log;
  for (const char* name : {"frame-00000.png", "frame-00002.png"})
    EXPECT_TRUE(readPng(a / name).rgba == readPng(b / name).rgba) << name;
}

// ffprobe's frame count and size of a movie: "frames width height".
std::string probe(const fs::path& movie) {
  std::string out;
  test::runCommand(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height -of csv=p=0:nk=1 " +
          q(movie),
      &out);
  while (!out.empty() && (out.back() == '\n' || out.back() == ','))
    out.pop_back();
  return out;
}

TEST_F(MovieCli, ApplyMakesTheMovieOfEverySampleAndSideBySide) {
  const fs::path project = out_ / "p.fluxel", spec = out_ / "spec.json", outDir = out_ / "applied";
  std::string log;
  ASSERT_EQ(fluxel("movie " + q(dir_ / "still.tif") +
                       " --orbit data-y:60 --seconds 0.3 --fps 10 --save-project " + q(project) +
                       " --save-spec " + q(spec),
                   &log),
            0)
      << log;
  ASSERT_EQ(fluxel("apply " + q(project) + " --to " + q(dir_ / "series.tif") + " -o " + q(outDir) +
                       " --width 48 --height 40 --renderer cpu --movie " + q(spec),
                   &log),
            0)
      << log;
  EXPECT_EQ(probe(outDir / "project.mp4"), "48,40,3");
  EXPECT_EQ(probe(outDir / "series.mp4"), "48,40,3");
  // Two samples of 48 × 40 side by side, with a gap of 8 around and between.
  EXPECT_EQ(probe(outDir / "sheet.mp4"), "120,56,3");
  for (const auto& entry : fs::directory_iterator(outDir))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
