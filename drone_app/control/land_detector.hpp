#pragma once

// Ground contact without a sonar, the way PX4's land detector finds it: a drone resting on a
// surface neither moves up or down nor accelerates, whatever low thrust it commands, while one
// in the air at low thrust accelerates down and one hovering commands about its weight.
namespace alight::drone_app::control {

class LandDetector {
 public:
  struct Params {
    double max_thrust_fraction = 0.8;  // of the hover thrust: lower means it is pushing on nothing
    double max_vz_mps = 0.15;          // vertical speed, when it is known
    double max_accel_error = 1.0;      // |specific force| off g, m/s^2
    double max_rate_rad_s = 0.5;       // body rates
    double hold_s = 1.0;               // all of the above this long
  };
  LandDetector() : LandDetector(Params{}) {}
  explicit LandDetector(Params p) : p_(p) {}

  struct Sample {
    double thrust_fraction = 1;  // commanded thrust over hover thrust
    bool vz_known = false;
    double vz_mps = 0;
    double specific_force = 9.81;  // |accelerometer|, m/s^2
    double rate_rad_s = 0;         // |gyro|
  };
  // One control cycle; true once the drone has been at rest on a surface for hold_s.
  bool update(const Sample& s, double dt);
  void reset() { still_s_ = 0; }
  bool landed() const { return still_s_ >= p_.hold_s; }
  const Params& params() const { return p_; }

 private:
  Params p_;
  double still_s_ = 0;
};

}  // namespace alight::drone_app::control
