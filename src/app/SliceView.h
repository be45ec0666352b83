#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include <QImage>
#include <QRect>
#include <QWidget>

#include "core/Volume.h"
#include "render/FrameRequest.h"

namespace fluxel::app {

class Session;

// Orthogonal slices through a point of the active view's data, as Fiji's
// Orthogonal Views show them: the xy plane, the zy plane to its right and
// the xz plane below it, each channel in its colour over its display range
// (range_min to range_max, nothing else of the transfer function), added,
// at the data's physical aspect. A click or drag in a plane moves the point
// within it; the wheel steps through the plane's own axis. The corner
// cell reads out the point and every channel's value there; the point is
// marked with a crosshair in the active view while the slices show. Datasets of
// other grids are sliced on the view's world grid, as the views draw them.
class SliceView : public QWidget {
  Q_OBJECT

 public:
  enum Plane { XY = 0, ZY = 1, XZ = 2 };

  explicit SliceView(Session& session, QWidget* parent = nullptr);

  // The point, in voxels of the active view's grid; kept inside it.
  Extent point() const { return point_; }
  void setPoint(Extent point);
  // A plane's picture (one pixel per voxel, before scaling to the widget).
  const QImage& plane(Plane p);
  // Where a plane is drawn in the widget.
  QRect planeRect(Plane p) const;
  // The read-out of the corner cell.
  QString readout() const;

 signals:
  void pointChanged();

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void showEvent(QShowEvent* event) override;
  void hideEvent(QHideEvent* event) override;

 private:
  void invalidate();
  // The point, marked in the active view while the slices show.
  void showMarker();
  void layoutPlanes();
  void pick(QPoint at);
  // The active view's frame request, or none (no data, being placed).
  std::optional<FrameRequest> current() const;
  static std::vector<double> content(const std::optional<FrameRequest>& request);

  Session& session_;
  Extent extent_{};  // the grid sliced, as of the last change
  glm::dvec3 spacing_{1.0};
  Extent point_{};
  bool pointSet_ = false;
  std::vector<double> shown_;  // content() the planes were drawn from
  std::array<QImage, 3> planes_;
  std::array<bool, 3> stale_{true, true, true};
  std::array<QRect, 3> rects_;
  QRect readoutRect_;
  int dragging_ = -1;
};

}  // namespace fluxel::app
