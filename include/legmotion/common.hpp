// Types shared by every stage of the per-cycle pipeline.
#pragma once

#include <stdexcept>
#include <string>

namespace legmotion {

/// A leg. The integer values index per-side arrays ([0] left, [1] right).
enum class Side : int { Left = 0, Right = 1 };

inline Side other(Side s) { return s == Side::Left ? Side::Right : Side::Left; }
inline int index(Side s) { return static_cast<int>(s); }
inline const char* to_string(Side s) { return s == Side::Left ? "left" : "right"; }

/// A pose on the ground plane: position [m] and yaw [rad] in the world frame.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

/// Thrown when a setting, a configuration entry or an input is invalid.
/// `field()` names the offending entry (for example "timing.single_support").
class InvalidArgument : public std::invalid_argument {
 public:
  InvalidArgument(const std::string& field, const std::string& what)
      : std::invalid_argument(field + ": " + what), field_(field) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Wraps an angle to (-pi, pi].
double wrap_angle(double a);

}  // namespace legmotion
