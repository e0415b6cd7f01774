#pragma once
/// Protobuf schemas for MCAP: what Foxglove and other readers need to decode our messages from the
/// file alone.

#include <google/protobuf/descriptor.h>

#include <string>

namespace swarmtrack::recording {

/// Binary google.protobuf.FileDescriptorSet holding the file that defines `descriptor` and every
/// file it imports, transitively, dependencies first (MCAP "protobuf" schema encoding; the schema
/// name is descriptor->full_name()). Built at run time from the generated pool.
std::string FileDescriptorSetOf(const google::protobuf::Descriptor* descriptor);

}  // namespace swarmtrack::recording
