#pragma once
// Is the object the size of something the hand can grasp? A file read in the wrong unit
// (centimetres or millimetres taken for metres) makes an object tens to thousands of
// times the hand's size, and planning on it simulates candidates by the million and
// finds nothing. The hand's own size is the yardstick (hand::HandSpan).

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "hand/hand_model.h"

namespace dtgrasp::planner {

/// An object is far outside the hand's scale when its largest extent is more than
/// kMaxObjectToHand times the hand's span or less than kMinObjectToHand times it
/// (Barrett, span about 0.35 m: above about 3.5 m or below about 3.5 mm).
inline constexpr double kMaxObjectToHand = 10.0;
inline constexpr double kMinObjectToHand = 0.01;

struct ObjectScale {
  double object_size = 0.0;  ///< largest extent of the object's axis-aligned bounds, m
  double hand_span = 0.0;    ///< hand::HandSpan, m
  /// object_size / hand_span outside [kMinObjectToHand, kMaxObjectToHand].
  bool far_outside = false;
  /// When far_outside, how it compares: "40 times the span of the barrett_bh8 hand
  /// (0.347 m), far outside its scale (over 10 times)"; empty otherwise.
  std::string relation;
  /// When far_outside: "the object is 14 m across, " + relation; empty otherwise.
  std::string message;
};

/// Compares the object (its bounds in O, m) with the hand. A hand without collision
/// shapes (span 0) has no scale: never far outside.
ObjectScale CompareScale(const Eigen::AlignedBox3d& bounds, const hand::HandModel& hand);

}  // namespace dtgrasp::planner
