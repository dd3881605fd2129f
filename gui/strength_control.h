#pragma once
// A strength slider with a spin box beside it, kept in step: the slider for dragging, the
// spin box for typing an exact value.
#include <QWidget>
#include <utility>

class QDoubleSpinBox;
class QSlider;

namespace emotune::studio {

class StrengthControl : public QWidget {
  Q_OBJECT
 public:
  // Values from `min` to `max` in `step`s (the slider's resolution while dragged); the
  // arrow keys and the spin box's arrows move by `key_step` (a multiple of `step`), the
  // spin box shows `decimals`.
  StrengthControl(double min, double max, double step, int decimals, double key_step, QWidget* parent = nullptr);

  double value() const;
  // Sets both widgets without emitting anything.
  void set_value(double value);
  bool dragging() const;
  // Limits both widgets to [min, max] rounded inward to whole steps; the value is clamped
  // into it without emitting anything. Returns the limits kept.
  std::pair<double, double> set_range(double min, double max);
  double minimum() const;
  double maximum() const;
  QSlider* slider() const { return slider_; }
  QDoubleSpinBox* spin_box() const { return spin_; }

 signals:
  // Every new value, including each one while the slider is dragged.
  void changed(double value);
  // A finished change: slider released, keyboard or wheel step, spin box edit.
  void committed(double value);

 private:
  double step_;
  QSlider* slider_;
  QDoubleSpinBox* spin_;
};

}  // namespace emotune::studio
