#include "strength_control.h"

#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QSignalBlocker>
#include <QSlider>
#include <cmath>

namespace emotune::studio {

StrengthControl::StrengthControl(double min, double max, double step, int decimals, double key_step, QWidget* parent)
    : QWidget(parent), step_(step) {
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setSingleStep(std::max(1, int(std::lround(key_step / step))));
  slider_->setPageStep(int(std::lround(0.5 / step)));
  slider_->setTickPosition(QSlider::TicksBelow);
  slider_->setTickInterval(int(std::lround(1.0 / step)) / 2);
  slider_->setMinimumWidth(120);
  spin_ = new QDoubleSpinBox(this);
  spin_->setSingleStep(key_step);
  spin_->setDecimals(decimals);
  set_range(min, max);
  spin_->setKeyboardTracking(false);
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(slider_, 1);
  layout->addWidget(spin_);

  connect(slider_, &QSlider::valueChanged, this, [this](int position) {
    const double v = position * step_;
    {
      const QSignalBlocker block(spin_);
      spin_->setValue(v);
    }
    emit changed(v);
    if (!slider_->isSliderDown()) emit committed(v);
  });
  connect(slider_, &QSlider::sliderReleased, this, [this] { emit committed(value()); });
  connect(spin_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    {
      const QSignalBlocker block(slider_);
      slider_->setValue(int(std::lround(v / step_)));
    }
    emit changed(v);
    emit committed(v);
  });
}

double StrengthControl::value() const { return spin_->value(); }

void StrengthControl::set_value(double value) {
  const QSignalBlocker a(slider_), b(spin_);
  slider_->setValue(int(std::lround(value / step_)));
  spin_->setValue(value);
}

bool StrengthControl::dragging() const { return slider_->isSliderDown(); }

std::pair<double, double> StrengthControl::set_range(double min, double max) {
  const QSignalBlocker a(slider_), b(spin_);
  // Inward, so that no slider position lies outside [min, max].
  slider_->setRange(int(std::ceil(min / step_ - 1e-9)), int(std::floor(max / step_ + 1e-9)));
  spin_->setRange(minimum(), maximum());
  return {minimum(), maximum()};
}

double StrengthControl::minimum() const { return slider_->minimum() * step_; }
double StrengthControl::maximum() const { return slider_->maximum() * step_; }

}  // namespace emotune::studio
