#include "app/SliceView.h"

#include <algorithm>
#include <cmath>

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include "app/Session.h"
#include "core/Error.h"

namespace fluxel::app {

namespace {

constexpr int kGap = 4;

double valueAt(const Volume& v, std::size_t x, std::size_t y, std::size_t z) {
  const Extent e = v.extent();
  const std::size_t i = (z * e.y + y) * e.x + x;
  switch (v.type()) {
    case VoxelType::UInt8:
      return v.voxels<std::uint8_t>()[i];
    case VoxelType::UInt16:
      return v.voxels<std::uint16_t>()[i];
    case VoxelType::Float32:
      return static_cast<double>(v.voxels<float>()[i]);
  }
  return 0.0;
}

}  // namespace

SliceView::SliceView(Session& session, QWidget* parent) : QWidget(parent), session_(session) {
  setMinimumSize(240, 200);
  setMouseTracking(false);
  connect(&session_, &Session::settingsChanged, this, &SliceView::invalidate);
  connect(&session_, &Session::structureChanged, this, &SliceView::invalidate);
  connect(&session_, &Session::activeViewChanged, this, &SliceView::invalidate);
}

std::optional<FrameRequest> SliceView::current() const {
  try {
    return session_.request(session_.activeView(), 1, 1);
  } catch (const Error&) {
    return std::nullopt;
  }
}

// What the planes show: the voxels (ids, versions) and each channel's
// colour, visibility and display range. Camera moves leave it alone.
std::vector<double> SliceView::content(const std::optional<FrameRequest>& r) {
  std::vector<double> key;
  if (!r)
    return key;
  for (const RenderChannel& c : r->channels) {
    key.insert(key.end(),
               {static_cast<double>(c.volume->id()), static_cast<double>(c.volume->version()),
                c.settings.visible ? 1.0 : 0.0, c.settings.color.r, c.settings.color.g,
                c.settings.color.b, c.settings.rangeMin, c.settings.rangeMax});
  }
  return key;
}

void SliceView::invalidate() {
  if (!isVisible()) {
    shown_.clear();  // looked at again when shown
    return;
  }
  const std::optional<FrameRequest> r = current();
  const std::vector<double> now = content(r);
  if (now == shown_ && !shown_.empty())
    return;  // a camera move, another view: nothing to redraw here
  shown_ = now;
  stale_ = {true, true, true};
  extent_ = r ? r->channels.front().volume->extent() : Extent{};
  spacing_ = r ? r->channels.front().volume->spacing() : glm::dvec3(1.0);
  const Extent e = extent_;
  if (e.x > 0 && (!pointSet_ || point_.x >= e.x || point_.y >= e.y || point_.z >= e.z)) {
    point_ = {e.x / 2, e.y / 2, e.z / 2};  // new data: the centre
    pointSet_ = true;
    showMarker();
  }
  layoutPlanes();
  update();
}

void SliceView::showEvent(QShowEvent*) {
  invalidate();
  showMarker();
}

void SliceView::hideEvent(QHideEvent*) {
  session_.setSliceMarker(std::nullopt);
}

void SliceView::showMarker() {
  if (isVisible() && pointSet_) {
    session_.setSliceMarker(glm::vec3(static_cast<float>(point_.x), static_cast<float>(point_.y),
                                      static_cast<float>(point_.z)));
  }
}

void SliceView::setPoint(Extent p) {
  const Extent e = extent_;
  if (e.x == 0)
    return;
  p = {std::min(p.x, e.x - 1), std::min(p.y, e.y - 1), std::min(p.z, e.z - 1)};
  if (p == point_)
    return;
  // A plane changes only when the coordinate across it does.
  stale_[XY] = stale_[XY] || p.z != point_.z;
  stale_[ZY] = stale_[ZY] || p.x != point_.x;
  stale_[XZ] = stale_[XZ] || p.y != point_.y;
  point_ = p;
  pointSet_ = true;
  update();
  showMarker();
  emit pointChanged();
}

const QImage& SliceView::plane(Plane which) {
  if (!stale_[which])
    return planes_[which];
  stale_[which] = false;
  planes_[which] = QImage();
  const std::optional<FrameRequest> request = current();
  if (!request)
    return planes_[which];
  const FrameRequest& r = *request;
  const Extent e = r.channels.front().volume->extent();
  const std::size_t w = which == ZY ? e.z : e.x;
  const std::size_t h = which == XZ ? e.z : e.y;
  std::vector<glm::vec3> sum(w * h, glm::vec3(0.0f));
  for (const RenderChannel& c : r.channels) {
    if (!c.settings.visible)
      continue;
    const double lo = c.settings.rangeMin, span = c.settings.rangeMax - c.settings.rangeMin;
    for (std::size_t v = 0; v < h; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const double value = which == XY   ? valueAt(*c.volume, u, v, point_.z)
                             : which == ZY ? valueAt(*c.volume, point_.x, v, u)
                                           : valueAt(*c.volume, u, point_.y, v);
        const auto t = static_cast<float>(std::clamp((value - lo) / span, 0.0, 1.0));
        sum[v * w + u] += c.settings.color * t;
      }
    }
  }
  QImage image(static_cast<int>(w), static_cast<int>(h), QImage::Format_RGB32);
  for (std::size_t v = 0; v < h; ++v) {
    auto* line = reinterpret_cast<QRgb*>(image.scanLine(static_cast<int>(v)));
    for (std::size_t u = 0; u < w; ++u) {
      const glm::vec3 c = glm::clamp(sum[v * w + u], 0.0f, 1.0f) * 255.0f;
      line[u] = qRgb(static_cast<int>(std::lround(c.r)), static_cast<int>(std::lround(c.g)),
                     static_cast<int>(std::lround(c.b)));
    }
  }
  planes_[which] = image;
  return planes_[which];
}

void SliceView::layoutPlanes() {
  const Extent e = extent_;
  if (e.x == 0) {
    rects_ = {};
    readoutRect_ = rect();
    return;
  }
  const glm::dvec3 s = spacing_;
  const double X = static_cast<double>(e.x) * s.x, Y = static_cast<double>(e.y) * s.y,
               Z = static_cast<double>(e.z) * s.z;
  const double scale = std::min((width() - kGap) / (X + Z), (height() - kGap) / (Y + Z));
  const int w = std::max(1, static_cast<int>(X * scale)),
            h = std::max(1, static_cast<int>(Y * scale)),
            d = std::max(1, static_cast<int>(Z * scale));
  rects_[XY] = QRect(0, 0, w, h);
  rects_[ZY] = QRect(w + kGap, 0, d, h);
  rects_[XZ] = QRect(0, h + kGap, w, d);
  readoutRect_ =
      QRect(w + kGap, h + kGap, std::max(0, width() - w - kGap), std::max(0, height() - h - kGap));
}

QRect SliceView::planeRect(Plane p) const {
  return rects_[p];
}

QString SliceView::readout() const {
  FrameRequest r;
  try {
    r = session_.request(session_.activeView(), 1, 1);
  } catch (const Error& e) {
    return QString::fromUtf8(e.what());
  }
  const Extent e = r.channels.front().volume->extent();
  QString text = tr("x %1  y %2  z %3\n(of %4 × %5 × %6)")
                     .arg(point_.x)
                     .arg(point_.y)
                     .arg(point_.z)
                     .arg(e.x)
                     .arg(e.y)
                     .arg(e.z);
  // The request holds the channels of the datasets that have data, in order.
  std::vector<ViewChannel> names;
  for (const ViewChannel& c : session_.viewChannels(session_.activeView())) {
    if (session_.scene().datasets.at(c.dataset).data)
      names.push_back(c);
  }
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    const QString name = c < names.size() ? names[c].name : tr("Channel %1").arg(c + 1);
    text += QString("\n%1: %2")
                .arg(name)
                .arg(valueAt(*r.channels[c].volume, point_.x, point_.y, point_.z), 0, 'g', 6);
  }
  return text;
}

void SliceView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), Qt::black);
  if (rects_[XY].isEmpty()) {
    painter.setPen(Qt::lightGray);
    painter.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap, readout());
    return;
  }
  for (Plane p : {XY, ZY, XZ}) {
    const QImage& image = plane(p);
    if (image.isNull())
      continue;
    painter.drawImage(rects_[p], image);
    // The crosshair: where the other two planes cut this one.
    const QRect& r = rects_[p];
    const auto u = static_cast<double>(p == ZY ? point_.z : point_.x);
    const auto v = static_cast<double>(p == XZ ? point_.z : point_.y);
    const double px = r.left() + (u + 0.5) / image.width() * r.width();
    const double py = r.top() + (v + 0.5) / image.height() * r.height();
    painter.setPen(QPen(QColor(255, 220, 0, 170), 1));
    painter.drawLine(QPointF(r.left(), py), QPointF(r.right() + 1, py));
    painter.drawLine(QPointF(px, r.top()), QPointF(px, r.bottom() + 1));
  }
  painter.setPen(Qt::lightGray);
  painter.drawText(readoutRect_.adjusted(6, 4, -4, -4), Qt::AlignLeft | Qt::AlignTop, readout());
}

void SliceView::pick(QPoint at) {
  if (dragging_ < 0)
    return;
  const auto p = static_cast<Plane>(dragging_);
  const QImage& image = plane(p);
  const QRect& r = rects_[p];
  if (image.isNull() || r.isEmpty())
    return;
  auto to = [](int pos, int start, int length, int count) {
    const double f = (pos - start + 0.5) / length;
    return static_cast<std::size_t>(std::clamp(static_cast<int>(f * count), 0, count - 1));
  };
  const std::size_t u = to(at.x(), r.left(), r.width(), image.width());
  const std::size_t v = to(at.y(), r.top(), r.height(), image.height());
  Extent next = point_;
  if (p == XY)
    next = {u, v, point_.z};
  else if (p == ZY)
    next = {point_.x, v, u};
  else
    next = {u, point_.y, v};
  setPoint(next);
}

void SliceView::mousePressEvent(QMouseEvent* event) {
  dragging_ = -1;
  for (Plane p : {XY, ZY, XZ}) {
    if (rects_[p].contains(event->position().toPoint()))
      dragging_ = p;
  }
  pick(event->position().toPoint());
}

void SliceView::mouseMoveEvent(QMouseEvent* event) {
  if (event->buttons() & Qt::LeftButton)
    pick(event->position().toPoint());
}

void SliceView::wheelEvent(QWheelEvent* event) {
  const QPoint at = event->position().toPoint();
  const int step = event->angleDelta().y() > 0 ? 1 : event->angleDelta().y() < 0 ? -1 : 0;
  auto moved = [step](std::size_t c) {
    return static_cast<std::size_t>(std::max<long>(0, static_cast<long>(c) + step));
  };
  if (rects_[XY].contains(at))
    setPoint({point_.x, point_.y, moved(point_.z)});
  else if (rects_[ZY].contains(at))
    setPoint({moved(point_.x), point_.y, point_.z});
  else if (rects_[XZ].contains(at))
    setPoint({point_.x, moved(point_.y), point_.z});
  event->accept();
}

void SliceView::resizeEvent(QResizeEvent*) {
  layoutPlanes();
}

}  // namespace fluxel::app
