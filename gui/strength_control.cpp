#include "strength_control.h"

#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QSignalBlocker>
#include <QSlider>
#include <cmath>

namespace emotune::studio {

StrengthControl::StrengthControl(double min, double max, double step, int decimals, QWidget* parent)
    : QWidget(parent), step_(step) {
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setRange(int(std::lround(min / step)), int(std::lround(max / step)));
  slider_->setPageStep(int(std::lround(0.5 / step)));
  slider_->setTickPosition(QSlider::TicksBelow);
  slider_->setTickInterval(int(std::lround(1.0 / step)) / 2);
  slider_->setMinimumWidth(220);
  spin_ = new QDoubleSpinBox(this);
  spin_->setRange(min, max);
  spin_->setSingleStep(step);
  spin_->setDecimals(decimals);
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

}  // namespace emotune::studio
