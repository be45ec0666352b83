#include "io/VideoEncoder.h"

#include <algorithm>
#include <cmath>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <glm/common.hpp>

#include "core/Error.h"

namespace fluxel {

namespace {

std::string avError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

}  // namespace

struct VideoEncoder::Impl {
  std::filesystem::path file;
  VideoSettings settings;
  std::size_t width = 0, height = 0;  // encoded
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  std::vector<std::uint8_t> padded;  // RGBA at the encoded size
  std::int64_t next = 0;             // the next frame's number
  bool headerWritten = false, finished = false;

  [[noreturn]] void fail(const std::string& what, int code) const {
    throw Error(ErrorCode::WriteFailed, file, what + ": " + avError(code));
  }

  // Sends a frame (or, with nullptr, the end) and writes every packet ready.
  void send(AVFrame* f) {
    int rc = avcodec_send_frame(codec, f);
    if (rc < 0)
      fail("encoding a frame failed", rc);
    for (;;) {
      rc = avcodec_receive_packet(codec, packet);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF)
        return;
      if (rc < 0)
        fail("encoding a frame failed", rc);
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      rc = av_interleaved_write_frame(format, packet);
      if (rc < 0)
        fail("writing the movie failed", rc);
    }
  }

  ~Impl() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (format->pb)
        avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }
};

VideoEncoder::VideoEncoder(const std::filesystem::path& file, const VideoSettings& s)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.file = file;
  m.settings = s;
  if (s.width == 0 || s.height == 0 || s.width > 16384 || s.height > 16384)
    throw Error(ErrorCode::InvalidArgument, file,
                "a movie's frames must be 1 to 16384 pixels across, not " +
                    std::to_string(s.width) + " × " + std::to_string(s.height));
  if (!(s.fps > 0.0 && s.fps <= 1000.0))
    throw Error(ErrorCode::InvalidArgument, file, "frames per second must be more than 0");
  m.width = s.width + s.width % 2;
  m.height = s.height + s.height % 2;
  av_log_set_level(AV_LOG_ERROR);

  const AVCodec* h264 = avcodec_find_encoder_by_name("libx264");
  if (!h264)
    h264 = avcodec_find_encoder(AV_CODEC_ID_H264);
  if (!h264)
    throw Error(ErrorCode::Unsupported, file,
                "this FFmpeg has no H.264 encoder (Debian's libavcodec has libx264)");

  int rc = avformat_alloc_output_context2(&m.format, nullptr, "mp4", file.string().c_str());
  if (rc < 0 || !m.format)
    m.fail("the MP4 writer could not start", rc);
  m.stream = avformat_new_stream(m.format, nullptr);
  m.codec = avcodec_alloc_context3(h264);
  m.frame = av_frame_alloc();
  m.packet = av_packet_alloc();
  if (!m.stream || !m.codec || !m.frame || !m.packet)
    m.fail("out of memory", AVERROR(ENOMEM));

  const AVRational rate = av_d2q(s.fps, 1000000);
  m.codec->width = static_cast<int>(m.width);
  m.codec->height = static_cast<int>(m.height);
  m.codec->pix_fmt = AV_PIX_FMT_YUV420P;
  m.codec->time_base = av_inv_q(rate);
  m.codec->framerate = rate;
  m.codec->gop_size = std::max(1, static_cast<int>(std::lround(s.fps)) * 2);
  m.codec->color_range = AVCOL_RANGE_MPEG;
  m.codec->colorspace = AVCOL_SPC_SMPTE170M;
  m.codec->color_primaries = AVCOL_PRI_BT709;
  m.codec->color_trc = AVCOL_TRC_IEC61966_2_1;
  if (m.format->oformat->flags & AVFMT_GLOBALHEADER)
    m.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (s.bitrateKbps > 0.0) {
    m.codec->bit_rate = static_cast<std::int64_t>(s.bitrateKbps * 1000.0);
  } else {
    av_opt_set_double(m.codec->priv_data, "crf", std::clamp(s.quality, 0.0, 51.0), 0);
  }
  av_opt_set(m.codec->priv_data, "preset", "medium", 0);
  rc = avcodec_open2(m.codec, h264, nullptr);
  if (rc < 0)
    m.fail("the H.264 encoder could not start", rc);
  rc = avcodec_parameters_from_context(m.stream->codecpar, m.codec);
  if (rc < 0)
    m.fail("the H.264 encoder could not start", rc);
  m.stream->time_base = m.codec->time_base;
  m.stream->avg_frame_rate = rate;

  m.frame->format = m.codec->pix_fmt;
  m.frame->width = m.codec->width;
  m.frame->height = m.codec->height;
  rc = av_frame_get_buffer(m.frame, 0);
  if (rc < 0)
    m.fail("out of memory", rc);
  m.sws = sws_getContext(m.codec->width, m.codec->height, AV_PIX_FMT_RGBA, m.codec->width,
                         m.codec->height, AV_PIX_FMT_YUV420P, SWS_BICUBIC | SWS_ACCURATE_RND,
                         nullptr, nullptr, nullptr);
  if (!m.sws)
    m.fail("the colour conversion could not start", AVERROR(EINVAL));
  // RGB in, BT.601 limited range out.
  sws_setColorspaceDetails(m.sws, sws_getCoefficients(SWS_CS_ITU601), 1,
                           sws_getCoefficients(SWS_CS_ITU601), 0, 0, 1 << 16, 1 << 16);

  rc = avio_open(&m.format->pb, file.string().c_str(), AVIO_FLAG_WRITE);
  if (rc < 0)
    m.fail("could not open the file to write", rc);
  AVDictionary* options = nullptr;
  av_dict_set(&options, "movflags", "+faststart", 0);
  rc = avformat_write_header(m.format, &options);
  av_dict_free(&options);
  if (rc < 0)
    m.fail("writing the movie's header failed", rc);
  m.headerWritten = true;

  if (m.width != s.width || m.height != s.height) {
    m.padded.assign(m.width * m.height * 4, 255);
    const auto c = glm::clamp(s.padColor, 0.0f, 1.0f) * 255.0f + 0.5f;
    for (std::size_t i = 0; i < m.width * m.height; ++i) {
      m.padded[i * 4 + 0] = static_cast<std::uint8_t>(c.r);
      m.padded[i * 4 + 1] = static_cast<std::uint8_t>(c.g);
      m.padded[i * 4 + 2] = static_cast<std::uint8_t>(c.b);
    }
  }
}

VideoEncoder::~VideoEncoder() = default;

std::size_t VideoEncoder::encodedWidth() const {
  return impl_->width;
}
std::size_t VideoEncoder::encodedHeight() const {
  return impl_->height;
}

void VideoEncoder::add(const Image& image) {
  Impl& m = *impl_;
  if (m.finished)
    throw Error(ErrorCode::InvalidArgument, m.file, "a frame after the movie was finished");
  if (image.width != m.settings.width || image.height != m.settings.height)
    throw Error(ErrorCode::InvalidArgument, m.file,
                "frame " + std::to_string(m.next) + " is " + std::to_string(image.width) + " × " +
                    std::to_string(image.height) + ", the movie " +
                    std::to_string(m.settings.width) + " × " + std::to_string(m.settings.height));
  const std::uint8_t* rgba = image.rgba.data();
  if (!m.padded.empty()) {
    for (std::size_t y = 0; y < image.height; ++y)
      std::copy_n(image.pixel(0, y), image.width * 4, &m.padded[y * m.width * 4]);
    rgba = m.padded.data();
  }
  int rc = av_frame_make_writable(m.frame);
  if (rc < 0)
    m.fail("out of memory", rc);
  const std::uint8_t* source[1] = {rgba};
  const int stride[1] = {static_cast<int>(m.width * 4)};
  sws_scale(m.sws, source, stride, 0, static_cast<int>(m.height), m.frame->data, m.frame->linesize);
  m.frame->pts = m.next++;
  m.send(m.frame);
}

void VideoEncoder::finish() {
  Impl& m = *impl_;
  if (m.finished)
    return;
  m.finished = true;
  m.send(nullptr);
  const int rc = av_write_trailer(m.format);
  if (rc < 0)
    m.fail("writing the movie's index failed", rc);
  avio_closep(&m.format->pb);
}

}  // namespace fluxel
