#include "app/LayerOrderEditor.h"

#include <algorithm>

#include <QAbstractItemModel>
#include <QHBoxLayout>
#include <QListWidget>
#include <QPixmap>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include "app/Session.h"
#include "core/RenderSettings.h"

namespace fluxel::app {

LayerOrderEditor::LayerOrderEditor(Session& session, QWidget* parent)
    : QWidget(parent), session_(session) {
  auto* row = new QHBoxLayout(this);
  row->setContentsMargins(0, 0, 0, 0);
  list_ = new QListWidget(this);
  list_->setObjectName("layer_order.layers");
  list_->setDragDropMode(QAbstractItemView::InternalMove);
  list_->setDefaultDropAction(Qt::MoveAction);
  list_->setSizeAdjustPolicy(QAbstractScrollArea::AdjustIgnored);
  auto* buttons = new QVBoxLayout;
  up_ = new QPushButton(tr("Up"), this);
  up_->setObjectName("layer_order.up");
  up_->setToolTip(tr("Lay the selected channel over the one above it"));
  down_ = new QPushButton(tr("Down"), this);
  down_->setObjectName("layer_order.down");
  down_->setToolTip(tr("Put the selected channel under the one below it"));
  buttons->addWidget(up_);
  buttons->addWidget(down_);
  buttons->addStretch(1);
  row->addWidget(list_, 1);
  row->addLayout(buttons);
  connect(up_, &QPushButton::clicked, this, [this] { move(-1); });
  connect(down_, &QPushButton::clicked, this, [this] { move(+1); });
  // A drag within the list moves a row: the order is read back from it once
  // the drop is over (the report rebuilds the list).
  connect(list_->model(), &QAbstractItemModel::rowsMoved, this, &LayerOrderEditor::report,
          Qt::QueuedConnection);
}

void LayerOrderEditor::showOrder(const std::vector<std::size_t>& order) {
  showing_ = true;
  const QSignalBlocker block(list_);
  const int selected = selectAfter_ >= 0 ? selectAfter_ : list_->currentRow();
  list_->clear();
  const std::vector<ViewChannel> channels = session_.viewChannels(session_.activeView());
  const std::vector<std::size_t> stack = layerStack(order, channels.size());
  for (auto it = stack.rbegin(); it != stack.rend(); ++it) {  // top first
    const ViewChannel& c = channels[*it];
    QPixmap swatch(12, 12);
    swatch.fill(QColor::fromRgbF(c.color.r, c.color.g, c.color.b));
    auto* item = new QListWidgetItem(QIcon(swatch), c.name, list_);
    item->setData(Qt::UserRole, static_cast<qulonglong>(*it));
  }
  if (selected >= 0 && selected < list_->count())
    list_->setCurrentRow(selected);
  up_->setEnabled(list_->count() > 1);
  down_->setEnabled(list_->count() > 1);
  // As tall as its rows (up to eight, then it scrolls): no blank below them.
  const int rows = std::clamp(list_->count(), 1, 8);
  const int rowHeight = list_->count() > 0 ? list_->sizeHintForRow(0) : fontMetrics().height() + 4;
  list_->setFixedHeight(rows * rowHeight + 2 * list_->frameWidth());
  showing_ = false;
}

void LayerOrderEditor::move(int by) {
  const int row = list_->currentRow();
  const int to = row + by;
  if (row < 0 || to < 0 || to >= list_->count())
    return;
  // The list follows the model: report the swapped order, and the rebuilt
  // list selects the channel where it went.
  std::vector<std::size_t> topFirst;
  for (int i = 0; i < list_->count(); ++i)
    topFirst.push_back(list_->item(i)->data(Qt::UserRole).toULongLong());
  std::swap(topFirst[static_cast<std::size_t>(row)], topFirst[static_cast<std::size_t>(to)]);
  selectAfter_ = to;
  emit orderChanged(std::vector<std::size_t>(topFirst.rbegin(), topFirst.rend()));
  selectAfter_ = -1;
}

void LayerOrderEditor::report() {
  if (showing_)
    return;
  std::vector<std::size_t> bottomToTop;
  for (int i = list_->count() - 1; i >= 0; --i)
    bottomToTop.push_back(list_->item(i)->data(Qt::UserRole).toULongLong());
  emit orderChanged(bottomToTop);
}

}  // namespace fluxel::app
