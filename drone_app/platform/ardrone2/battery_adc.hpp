#pragma once

#include <array>
#include <cstdint>

// The battery voltage through the TWL4030 companion chip's MADC, on /dev/i2c-1: the register
// writes that start a conversion of ADCIN0 and the result's decoding. Registers and the
// 0.013595166 V per count slope (a fit of a bench supply from 9 to 12.5 V) from Paparazzi and
// FI-Air's AR.Drone 2 battery readers.
namespace alight::drone_app::ardrone2 {

struct I2cWrite {
  uint8_t slave;
  uint8_t reg;
  uint8_t value;
};

inline constexpr uint8_t kTwlClockSlave = 0x49;
inline constexpr uint8_t kTwlMadcSlave = 0x4a;
inline constexpr uint8_t kMadcCtrlSw1 = 0x12;
inline constexpr uint8_t kMadcStartAll = 0x20;   // CTRL_SW1 bit 5: convert the selected channels
inline constexpr uint8_t kMadcEndOfConversion = 0x02;
inline constexpr uint8_t kMadcGpch0Lsb = 0x37;
inline constexpr uint8_t kMadcGpch0Msb = 0x38;
inline constexpr double kVoltsPerCount = 0.013595166;

// Once at start-up: the MADC's clocks, power, ADCIN0 selected and averaged.
inline constexpr std::array<I2cWrite, 4> kMadcSetup{{
    {kTwlClockSlave, 0x91, 0x90},  // GPBR1: MADC_HFCLK_EN | DEFAULT_MADC_CLK_EN
    {kTwlMadcSlave, 0x00, 0x01},   // CTRL1: MADC on
    {kTwlMadcSlave, 0x06, 0x01},   // SW1SELECT_LSB: ADCIN0
    {kTwlMadcSlave, 0x08, 0x01},   // SW1AVERAGE_LSB: average ADCIN0
}};

// The 10-bit result: LSB register bits 7-6 are the low bits, the MSB register the high eight.
inline uint16_t madc_counts(uint8_t lsb, uint8_t msb) { return static_cast<uint16_t>((lsb >> 6) | (msb << 2)); }
inline double battery_volts(uint16_t counts) { return counts * kVoltsPerCount; }
// Linear between empty and full; clamped to 0..1.
double battery_fraction(double volts, double empty_v, double full_v);

}  // namespace alight::drone_app::ardrone2
