#include "planner/scale.h"

#include <iomanip>
#include <sstream>

namespace dtgrasp::planner {

namespace {

// A factor as people write it: 70, 1400, 2.5.
std::string Factor(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(v >= 10.0 ? 0 : 1) << v;
  return s.str();
}

}  // namespace

ObjectScale CompareScale(const Eigen::AlignedBox3d& bounds, const hand::HandModel& hand) {
  ObjectScale s;
  s.object_size = bounds.isEmpty() ? 0.0 : bounds.sizes().maxCoeff();
  s.hand_span = hand::HandSpan(hand);
  if (!(s.hand_span > 0.0)) return s;
  const double ratio = s.object_size / s.hand_span;
  const bool large = ratio > kMaxObjectToHand;
  s.far_outside = large || ratio < kMinObjectToHand;
  if (!s.far_outside) return s;
  std::ostringstream msg;
  msg << std::setprecision(3);
  if (large) {
    msg << Factor(ratio) << " times";
  } else {
    msg << "1/" << Factor(1.0 / ratio) << " of";
  }
  msg << " the span of the " << hand.name() << " hand (" << s.hand_span << " m), far outside its scale ("
      << (large ? "over " + Factor(kMaxObjectToHand) + " times" : "under 1/" + Factor(1.0 / kMinObjectToHand))
      << ")";
  s.relation = msg.str();
  std::ostringstream full;
  full << std::setprecision(3) << "the object is " << s.object_size << " m across, " << s.relation;
  s.message = full.str();
  return s;
}

}  // namespace dtgrasp::planner
