#include "message_bar.h"

namespace emotune::studio {

MessageBar::MessageBar(QWidget* parent) : QLabel(parent) {
  setWordWrap(true);
  setTextInteractionFlags(Qt::TextSelectableByMouse);
  hide();
}

void MessageBar::show_info(const QString& text) {
  setStyleSheet("QLabel { background: #2a3a4c; color: #e0ecff; padding: 6px; border-radius: 4px; }");
  setText(text);
  setVisible(!text.isEmpty());
}

void MessageBar::show_error(const QString& text) {
  setStyleSheet("QLabel { background: #5c2a2a; color: #ffe0e0; padding: 6px; border-radius: 4px; }");
  setText(text);
  setVisible(!text.isEmpty());
}

QString MessageBar::shown_text() const { return isHidden() ? QString() : text(); }

}  // namespace emotune::studio
