#include "drone_app/platform/ardrone2/battery_adc.hpp"

#include <algorithm>

namespace alight::drone_app::ardrone2 {

double battery_fraction(double volts, double empty_v, double full_v) {
  if (full_v <= empty_v) return 0;
  return std::clamp((volts - empty_v) / (full_v - empty_v), 0.0, 1.0);
}

}  // namespace alight::drone_app::ardrone2
