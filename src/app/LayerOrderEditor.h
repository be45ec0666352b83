#pragma once

#include <cstddef>
#include <vector>

#include <QWidget>

class QListWidget;
class QPushButton;

namespace fluxel::app {

class Session;

// The layered mode's stacking as a list of the active view's channels, top
// layer first, like the layer panel of an image editor: drag a channel, or
// select it and press Up or Down. Emits the order bottom to top, as the
// "layer_order" setting holds it. Widgets are named "layer_order.layers",
// "layer_order.up" and "layer_order.down".
class LayerOrderEditor : public QWidget {
  Q_OBJECT

 public:
  explicit LayerOrderEditor(Session& session, QWidget* parent = nullptr);

  // Shows `order` (a layer_order value, possibly partial) over the active
  // view's channels.
  void showOrder(const std::vector<std::size_t>& order);

 signals:
  void orderChanged(const std::vector<std::size_t>& bottomToTop);

 private:
  void move(int by);
  void report();

  Session& session_;
  QListWidget* list_ = nullptr;
  QPushButton* up_ = nullptr;
  QPushButton* down_ = nullptr;
  bool showing_ = false;
  int selectAfter_ = -1;  // the row to select when the list is rebuilt
};

}  // namespace fluxel::app
