#pragma once
// A message floating at the top of a widget (the photo view, the 3D view, the batch's
// table): information or an error, with a close button. It is no part of any layout, so
// showing or hiding it never moves a control.
#include <QFrame>

class QLabel;
class QToolButton;

namespace emotune::studio {

class MessageBar : public QFrame {
  Q_OBJECT
 public:
  // Floats over `anchor` (its parent), across its top, and follows its size.
  explicit MessageBar(QWidget* anchor);
  // Shows `text`; an empty text hides the bar (the problem is resolved).
  void show_info(const QString& text);
  void show_error(const QString& text);
  void clear();
  // The text shown, or empty when hidden.
  QString shown_text() const;
  bool is_error() const { return error_; }
  QToolButton* close_button() const { return close_; }

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void show_text(const QString& text, bool error);
  void place();

  QLabel* text_;
  QToolButton* close_;
  bool error_ = false;
};

}  // namespace emotune::studio
