#pragma once
/// Setters of Foxglove message fields shared by the recorders (run_recorder.cc,
/// videography_recorder.cc). Internal to swarmtrack::recording.

#include <google/protobuf/timestamp.pb.h>

#include <cstdint>

#include "foxglove/Color.pb.h"

namespace swarmtrack::recording {

/// `ns` nanoseconds since the run's start as a protobuf Timestamp.
inline void SetTime(std::uint64_t ns, google::protobuf::Timestamp* t) {
  t->set_seconds(static_cast<std::int64_t>(ns / 1000000000u));
  t->set_nanos(static_cast<std::int32_t>(ns % 1000000000u));
}

/// RGBA, each in [0, 1].
inline void SetColor(double r, double g, double b, double a, foxglove::Color* c) {
  c->set_r(r);
  c->set_g(g);
  c->set_b(b);
  c->set_a(a);
}

}  // namespace swarmtrack::recording
