#pragma once
/// Implementation interface of the vendor backends (Fast DDS, Cyclone DDS, in-process). Users use
/// transport.h; this header is public only because the typed Reader/Writer templates need it. It
/// has no vendor types: conversion between the neutral structs and the generated IDL types lives
/// in each backend's source.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "swarmtrack/core/types.h"
#include "swarmtrack/transport/result.h"
#include "swarmtrack/transport/topics.h"

namespace swarmtrack::transport::detail {

/// A sample that arrived but could not be converted (truncated, oversized, out of range).
struct Rejection {
  VehicleId sender = kInvalidVehicle;  ///< header.sender as received (may itself be bogus)
  std::string reason;
};

/// Where one taken sample came from: its DDS writer (ReaderBackend::TakeWithMeta identity, 0
/// unknown) and the writer's source timestamp (ns since the Unix epoch, the writer's wall clock at
/// write; -1 unknown).
struct SampleMeta {
  std::uint64_t writer = 0;
  std::int64_t source_timestamp_ns = -1;
};

struct EndpointSpec {
  std::string topic;  ///< full topic name (prefix applied)
  Qos qos;
  /// Reader only: drop samples written by writers of this reader's own participant (before any
  /// counting), e.g. an estimator's own consensus packets.
  bool ignore_own_participant = false;
};

class EndpointBackend {
 public:
  virtual ~EndpointBackend() = default;
  /// Number of matched remote endpoints (readers for a writer, writers for a reader).
  virtual Result<std::size_t> Matched() = 0;
  /// Blocks until Matched() >= count or the timeout; true if reached.
  virtual Result<bool> WaitForMatched(std::size_t count, std::chrono::nanoseconds timeout) = 0;
};

template <typename T>
class WriterBackend : public EndpointBackend {
 public:
  virtual Status Write(const T& sample) = 0;
  /// Blocks until every matched reliable reader acknowledged every sample written, or the timeout;
  /// true if they all did. This default is for a transport that delivers as it writes.
  virtual Result<bool> WaitForAcknowledgments(std::chrono::nanoseconds /*timeout*/) { return true; }
};

template <typename T>
class ReaderBackend : public EndpointBackend {
 public:
  /// Non-blocking: appends every sample not taken yet to `out` (converted), and every sample that
  /// failed conversion to `rejected`.
  virtual Status Take(std::vector<T>& out, std::vector<Rejection>& rejected) = 0;
  /// Take() plus, per sample appended to `out`, where it came from (`meta` grows with `out`): the
  /// DDS writer's identity (vendor-local, the same for every sample of one writer and different
  /// between writers; 0 = unknown) and its source timestamp. This default knows neither.
  virtual Status TakeWithMeta(std::vector<T>& out, std::vector<SampleMeta>& meta, std::vector<Rejection>& rejected) {
    Status st = Take(out, rejected);
    meta.resize(out.size());
    return st;
  }
  /// Blocks until at least one sample is available or the timeout; true if data is available.
  virtual Result<bool> Wait(std::chrono::nanoseconds timeout) = 0;
  /// Blocks until at least `count` samples are available (a sample that Take() then rejects may
  /// count too, so it never waits for more than arrived) or the timeout; true if any sample is
  /// available. Saves the application a wake-up per sample. This default wakes on the first.
  virtual Result<bool> WaitFor(std::size_t count, std::chrono::nanoseconds timeout) {
    (void)count;
    return Wait(timeout);
  }
};

/// One participant of one vendor.
class ParticipantBackend {
 public:
  virtual ~ParticipantBackend() = default;
  virtual Vendor vendor() const = 0;
  /// Returns a WriterBackend<T> / ReaderBackend<T> for the T that `kind` names.
  virtual Result<std::unique_ptr<EndpointBackend>> CreateWriter(MessageKind kind,
                                                                const EndpointSpec& spec) = 0;
  virtual Result<std::unique_ptr<EndpointBackend>> CreateReader(MessageKind kind,
                                                                const EndpointSpec& spec) = 0;
};

}  // namespace swarmtrack::transport::detail
