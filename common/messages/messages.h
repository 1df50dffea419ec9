#pragma once
// Conversion between the libraries' types and the idlc-generated C types of the DDS topics
// (idl/*.idl, "dtgrasp.h").
//
// Encoding: a holder object (JobRequestOut, TreeOut, ...) copies the library data into
// vectors it owns and fills a C sample whose sequences borrow them (transport::Borrow):
// write holder.sample() while the holder lives; never dds_sample_free it. Messages without
// sequences encode to a C struct by value (Encode(...)).
// Decoding: Decode*(sample) builds the library types from a received sample, checking
// everything a network peer could get wrong; every double is copied bit for bit, so a
// round trip reproduces the library value exactly.
//
// Every decode throws BadSample naming the field and the value, e.g.
// "JobRequest.mesh.vertices[17] = nan is not finite",
// "JobRequest.params.leaves = 0 is out of range [1, 64]" (docs/conventions.md §5).

#include <stdexcept>

namespace dtgrasp::messages {

/// A received sample that does not decode: a field out of range, a non-finite double, an
/// enum value no enumerator has, a rotation that is not one, a bounded string without its
/// NUL, sizes that disagree. what() names the message, the field (with its index) and the
/// value.
class BadSample : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace dtgrasp::messages
