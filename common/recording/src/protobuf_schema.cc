#include "swarmtrack/recording/protobuf_schema.h"

#include <google/protobuf/descriptor.pb.h>

#include <set>

namespace swarmtrack::recording {
namespace {

void Add(const google::protobuf::FileDescriptor* file, std::set<std::string>* seen,
         google::protobuf::FileDescriptorSet* out) {
  if (!seen->insert(file->name()).second) return;
  for (int i = 0; i < file->dependency_count(); ++i) Add(file->dependency(i), seen, out);
  file->CopyTo(out->add_file());
}

}  // namespace

std::string FileDescriptorSetOf(const google::protobuf::Descriptor* descriptor) {
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> seen;
  Add(descriptor->file(), &seen, &set);
  return set.SerializeAsString();
}

}  // namespace swarmtrack::recording
