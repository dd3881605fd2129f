#pragma once
// A one-line (wrapping) message at the top of a tab: information or an error.
#include <QLabel>

namespace emotune::studio {

class MessageBar : public QLabel {
  Q_OBJECT
 public:
  explicit MessageBar(QWidget* parent = nullptr);
  // Shows `text`; an empty text hides the bar.
  void show_info(const QString& text);
  void show_error(const QString& text);
  // The text shown, or empty when hidden.
  QString shown_text() const;
};

}  // namespace emotune::studio
