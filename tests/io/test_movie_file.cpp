// Movie specs as JSON (io/MovieFile.h) and MP4 files through FFmpeg
// (io/VideoEncoder.h), checked with FFmpeg's own ffprobe and decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/MovieFile.h"
#include "io/PngFile.h"
#include "io/ProjectFile.h"
#include "io/VideoEncoder.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

using json = nlohmann::ordered_json;

MovieSpec sampleSpec() {
  MovieSpec s;
  s.fps = 24.0;
  s.seconds = 3.5;
  s.width = 640;
  s.height = 480;
  s.orbit = MovieOrbit{2, OrbitFrame::Data, -90.0, Easing::EaseInOut};
  s.time = MovieTimeline{2, 9, 4.0};
  MovieKey a;
  a.time = 0.0;
  a.easing = Easing::EaseOut;
  a.view.values.emplace_back("camera.zoom", 1.5);
  a.view.values.emplace_back("mode", std::string("layered"));
  a.channels.push_back({1, {{{"alpha", 0.25}, {"color", glm::vec3(1.0f, 0.0f, 0.5f)}}}});
  MovieKey b;
  b.time = 2.0;
  b.meshes.push_back({0, {{{"opacity", 0.5}}}});
  s.keys = {a, b};
  s.encoding.quality = 23.0;
  return s;
}

std::string errorOf(const std::string& text) {
  try {
    movieFromJson(json::parse(text), "m.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MovieFile, ASpecComesBackAsItWasWritten) {
  const MovieSpec s = sampleSpec();
  const auto file = test::scratchDir("movie-file") / "m.json";
  writeMovieFile(s, file);
  const MovieSpec r = readMovieFile(file);
  EXPECT_EQ(movieToJson(r), movieToJson(s));
  EXPECT_EQ(r.orbit, s.orbit);
  EXPECT_EQ(r.time, s.time);
  ASSERT_EQ(r.keys.size(), 2u);
  EXPECT_EQ(r.keys[0].easing, Easing::EaseOut);
  EXPECT_EQ(r.keys[0].channels[0].first, 1u);
  EXPECT_EQ(r.keys[1].meshes[0].first, 0u);
}

TEST(MovieFile, AHandWrittenSpecNeedsOnlyWhatItSays) {
  const MovieSpec s = movieFromJson(
      json::parse(R"({"format": "fluxel-movie", "version": 1, "orbit": {"degrees": 180},
                      "keys": [{"time": 2, "view": {"camera.zoom": 2}}, {"time": 0}]})"),
      "m.json");
  EXPECT_DOUBLE_EQ(s.fps, 30.0);
  EXPECT_DOUBLE_EQ(s.seconds, 6.0);
  ASSERT_TRUE(s.orbit);
  EXPECT_EQ(s.orbit->axis, 1);
  EXPECT_EQ(s.orbit->frame, OrbitFrame::Screen);
  EXPECT_DOUBLE_EQ(s.keys[0].time, 0.0);  // sorted
}

TEST(MovieFile, ErrorsNameTheFileTheMemberAndItsPlace) {
  const std::string head = R"({"format": "fluxel-movie", "version": 1, )";
  EXPECT_NE(
      errorOf(head + R"("keys": [{"time": 0}, {"time": 1, "channels": {"0": {"alpha": 7}}}]})")
          .find("m.json: keys[1].channels.0: setting 'alpha'"),
      std::string::npos)
      << errorOf(head + R"("keys": [{"time": 0}, {"time": 1, "channels": {"0": {"alpha": 7}}}]})");
  EXPECT_NE(errorOf(head + R"("keys": [{"time": 1, "eased": "linear"}]})")
                .find("m.json: keys[0].eased: unknown member"),
            std::string::npos);
  EXPECT_NE(errorOf(head + R"("orbit": {"axis": "w"}})").find("m.json: orbit.axis: 'w'"),
            std::string::npos);
  EXPECT_NE(errorOf(head + R"("keys": [{"time": 0, "view": {"camera.zom": 1}}]})")
                .find("m.json: keys[0].view: unknown setting 'camera.zom'"),
            std::string::npos);
  EXPECT_NE(errorOf(head + R"("keys": [{"time": 0, "easing": "bouncy"}]})").find("keys[0].easing"),
            std::string::npos);
  EXPECT_NE(errorOf(head + R"("fps": 0})").find("m.json: fps must be"), std::string::npos);
  EXPECT_NE(errorOf(R"({"format": "fluxel-movie", "version": 7})").find("newer fluxel"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"format": "fluxel-project", "version": 1})").find("m.json: format"),
            std::string::npos);
  EXPECT_NE(errorOf(head + R"("keys": [{"time": 0, "channels": {"one": {}}}]})")
                .find("keys[0].channels.one"),
            std::string::npos);
}

TEST(MovieFile, AProjectKeepsItsMovie) {
  Project p;
  p.views.push_back(ProjectView{});
  p.movie = sampleSpec();
  const auto file = test::scratchDir("movie-project") / "p.fluxel";
  writeProject(p, file);
  const OpenedProject r = readProject(file);
  ASSERT_TRUE(r.project.movie);
  EXPECT_EQ(movieToJson(*r.project.movie), movieToJson(*p.movie));
  // A bad movie in a project names the project file and the place.
  std::string text = formatProject(p, file);
  text.replace(text.find("\"fps\": 24.0"), 11, "\"fps\": -1");
  try {
    parseProject(text, file);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("p.fluxel: movie: fps"), std::string::npos) << e.what();
  }
}

// A frame of smooth colour waves that move with k.
Image rampFrame(std::size_t w, std::size_t h, std::size_t k) {
  Image im(w, h);
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      std::uint8_t* p = im.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(128 + 100 * std::sin(double(x + 3 * k) / 25.0));
      p[1] = static_cast<std::uint8_t>(y * 255 / h);
      p[2] = static_cast<std::uint8_t>(128 + 100 * std::sin(double(x + y + k) / 20.0));
      p[3] = 255;
    }
  }
  return im;
}

double psnr(const Image& a, const Image& b) {
  double sum = 0.0, n = 0.0;
  for (std::size_t y = 0; y < a.height; ++y) {
    for (std::size_t x = 0; x < a.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.pixel(x, y)[c]) - double(b.pixel(x, y)[c]);
        sum += d * d;
        n += 1.0;
      }
    }
  }
  return 10.0 * std::log10(255.0 * 255.0 / std::max(sum / n, 1e-12));
}

TEST(VideoEncoder, WritesAnMp4ThatFfmpegReadsBackFrameForFrame) {
  const auto dir = test::scratchDir("video-encoder");
  const auto file = dir / "ramps.mp4";
  VideoSettings settings;
  settings.width = 161;  // odd: padded to 162 × 120
  settings.height = 119;
  settings.fps = 12.0;
  settings.quality = 18.0;
  settings.padColor = glm::vec3(0.0f);
  {
    // A temporary-looking name: the file is an MP4 whatever it is called.
    VideoEncoder encoder(dir / "ramps.mp4.tmp-1", settings);
    EXPECT_EQ(encoder.encodedWidth(), 162u);
    EXPECT_EQ(encoder.encodedHeight(), 120u);
    for (std::size_t k = 0; k < 30; ++k)
      encoder.add(rampFrame(161, 119, k));
    EXPECT_THROW(encoder.add(rampFrame(160, 119, 0)), Error);
    encoder.finish();
  }
  std::filesystem::rename(dir / "ramps.mp4.tmp-1", file);

  std::string out;
  ASSERT_EQ(test::runCommand("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                             "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_read_frames:"
                             "format=duration -of json " +
                                 test::shellQuote(file.string()),
                             &out),
            0)
      << out;
  const json probe = json::parse(out);
  const json& stream = probe["streams"][0];
  EXPECT_EQ(stream["codec_name"], "h264");
  EXPECT_EQ(stream["pix_fmt"], "yuv420p");
  EXPECT_EQ(stream["width"], 162);
  EXPECT_EQ(stream["height"], 120);
  EXPECT_EQ(stream["r_frame_rate"], "12/1");
  EXPECT_EQ(stream["nb_read_frames"], "30");
  EXPECT_NEAR(std::stod(probe["format"]["duration"].get<std::string>()), 2.5, 1e-3);

  // Frame 17 decoded (BT.601 limited range, converted back with accurate
  // rounding), against what went in: a PSNR over RGB of at least 35 dB.
  // x264 at CRF 18 gives 36.9 dB here; 4:2:0 chroma alone, losslessly
  // encoded, gives about 35.5. The padding column is in the pad colour.
  const auto decoded = dir / "decoded-17.png";
  ASSERT_EQ(test::runCommand(
                "ffmpeg -v error -y -i " + test::shellQuote(file.string()) +
                    " -vf 'select=eq(n\\,17),scale=flags=accurate_rnd+full_chroma_int+bicubic:"
                    "in_color_matrix=bt601:in_range=tv:out_range=pc,format=rgb24'"
                    " -frames:v 1 " +
                    test::shellQuote(decoded.string()),
                &out),
            0)
      << out;
  const Image frame = readPng(decoded);
  ASSERT_EQ(frame.width, 162u);
  Image cropped(161, 119);
  for (std::size_t y = 0; y < 119; ++y)
    std::copy_n(frame.pixel(0, y), 161 * 4, cropped.pixel(0, y));
  const double db = psnr(cropped, rampFrame(161, 119, 17));
  EXPECT_GT(db, 35.0);
  EXPECT_LT(frame.pixel(161, 119)[0] + frame.pixel(161, 60)[1], 40);
}

TEST(VideoEncoder, ABadPlaceOrSizeIsAnErrorNamingTheFile) {
  VideoSettings settings;
  settings.width = 64;
  settings.height = 64;
  try {
    VideoEncoder encoder("/no/such/folder/m.mp4", settings);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/folder/m.mp4"), std::string::npos);
  }
  settings.width = 0;
  EXPECT_THROW(VideoEncoder("x.mp4", settings), Error);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
