#include "message_bar.h"

#include <QEvent>
#include <QHBoxLayout>
#include <QLabel>
#include <QToolButton>

namespace emotune::studio {

namespace {
constexpr int kMargin = 8;  // from the anchor's edges
}

MessageBar::MessageBar(QWidget* anchor) : QFrame(anchor) {
  setObjectName("message");
  setAutoFillBackground(true);
  text_ = new QLabel(this);
  text_->setWordWrap(true);
  text_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  close_ = new QToolButton(this);
  close_->setText(QStringLiteral("×"));
  close_->setToolTip(tr("Close this message"));
  close_->setAutoRaise(true);
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(8, 4, 4, 4);
  layout->addWidget(text_, 1);
  layout->addWidget(close_, 0, Qt::AlignTop);
  connect(close_, &QToolButton::clicked, this, &MessageBar::clear);
  anchor->installEventFilter(this);
  hide();
}

void MessageBar::show_info(const QString& text) { show_text(text, false); }
void MessageBar::show_error(const QString& text) { show_text(text, true); }
void MessageBar::clear() { show_text(QString(), false); }

void MessageBar::show_text(const QString& text, bool error) {
  error_ = error && !text.isEmpty();
  setStyleSheet(error ? "QFrame#message { background: #5c2a2a; border-radius: 4px; } QLabel, QToolButton { color: #ffe0e0; }"
                      : "QFrame#message { background: #2a3a4c; border-radius: 4px; } QLabel, QToolButton { color: #e0ecff; }");
  text_->setText(text);
  setVisible(!text.isEmpty());
  if (!text.isEmpty()) {
    place();
    raise();
  }
}

QString MessageBar::shown_text() const { return isHidden() ? QString() : text_->text(); }

void MessageBar::place() {
  const QWidget* anchor = parentWidget();
  const int width = std::max(60, anchor->width() - 2 * kMargin);
  setGeometry(kMargin, kMargin, width, std::min(heightForWidth(width), std::max(30, anchor->height() - 2 * kMargin)));
}

bool MessageBar::eventFilter(QObject* watched, QEvent* event) {
  if (watched == parentWidget() && event->type() == QEvent::Resize && isVisible()) place();
  return QFrame::eventFilter(watched, event);
}

}  // namespace emotune::studio
