#pragma once
// A plain-text contacts file, so that dtgrasp's ε can be checked against any other tool
// on the very same contacts (`dtgrasp quality CONTACTS`).
//
// Format: one statement a line; '#' starts a comment (to the end of the line); blank
// lines are ignored; fields are separated by spaces or tabs; numbers are C decimal
// (e.g. 0.035, -1e-3). Lengths in any one unit (ε is scale-free), in the object frame.
//
//   # a grasp on a 7 cm sphere
//   center 0 0 0                 # centre of mass p_OCm (also spelt "centre"); required, once
//   max_radius 0.035             # torque scale r > 0: the largest centre-to-vertex
//                                #   distance; required, once
//   contact 0.035 0 0  -1 0 0    # point px py pz, then the unit normal nx ny nz pointing
//   contact -0.035 0 0  1 0 0    #   INTO the object (the applied force)
//
// Contacts may come before or after center/max_radius. Zero contacts is legal (ε = 0).
// A normal's length must be 1 within kUnitNormalTolerance (normals typed with a few
// digits, e.g. 0.577 0.577 0.577, are renormalised); any other length is an error, not
// silently normalised: it is a wrong file.

#include <filesystem>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "quality/quality.h"

namespace dtgrasp::quality {

/// How far from 1 a contact normal's length may be, read as a unit normal.
inline constexpr double kUnitNormalTolerance = 1e-3;

/// A malformed contacts file. what() is "SOURCE:LINE: message" (or "SOURCE: message"
/// for a missing statement), e.g. "grasp.txt:7: contact needs 6 numbers, got 5".
class ContactsFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ContactsFile {
  std::vector<Contact> contacts;
  Eigen::Vector3d p_OCm = Eigen::Vector3d::Zero();  ///< centre of mass
  double max_radius = 0.0;                          ///< torque scale r
};

/// Parses the format above. `source` names the input in error messages.
/// Throws ContactsFileError: unknown keyword, wrong count of numbers, a token that is
/// not a number, a non-finite value, a zero or non-unit normal, max_radius ≤ 0, center or
/// max_radius given twice or missing.
ContactsFile ParseContacts(std::istream& in, const std::string& source);

/// Reads and parses a file. Throws ContactsFileError (also when it cannot be opened).
ContactsFile ReadContactsFile(const std::filesystem::path& path);

/// Writes `file` in the format above (17 significant digits: doubles round-trip).
void WriteContacts(std::ostream& out, const ContactsFile& file);

}  // namespace dtgrasp::quality
