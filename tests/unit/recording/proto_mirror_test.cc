// The Protobuf mirrors (proto/swarmtrack/msg/*.proto) against the IDL (idl/swarmtrack/msg/*.idl):
// one .proto per .idl, one message per struct, the same fields in the same order with matching
// kinds. Fails when a field is added to, removed from or renamed on one side only. Also: the
// FileDescriptorSets we embed in recordings hold every import.

#include <google/protobuf/descriptor.pb.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "foxglove/FrameTransforms.pb.h"
#include "foxglove/Log.pb.h"
#include "foxglove/PosesInFrame.pb.h"
#include "foxglove/SceneUpdate.pb.h"
#include "swarmtrack/msg/Estimation.pb.h"
#include "swarmtrack/msg/Header.pb.h"
#include "swarmtrack/msg/System.pb.h"
#include "swarmtrack/msg/Vehicle.pb.h"
#include "swarmtrack/msg/Videography.pb.h"
#include "swarmtrack/recording/protobuf_schema.h"

namespace swarmtrack::recording {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::DescriptorPool;
using google::protobuf::FieldDescriptor;

struct IdlField {
  std::string type;  ///< e.g. "unsigned long long", "MessageHeader"
  std::string name;  ///< IDL escaped identifiers (_sequence) unescaped
  bool array = false;
};
struct IdlStruct {
  std::string name;
  std::vector<IdlField> fields;
};

// Mirrors that differ from the IDL on purpose, each with its reason (the test checks each one
// still holds, so an entry cannot go stale).
const std::map<std::string, std::string> kOmitted = {
    {"Consensus.mass_size", "the length of repeated `mass` (protoc's mass_size() accessor would clash)"},
};

std::string StripComments(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto c = line.find("//");
    out += (c == std::string::npos ? line : line.substr(0, c)) + "\n";
  }
  return out;
}

/// Structs of one IDL text (the subset of IDL our files use: @final structs of scalar, struct and
/// fixed-array members, @key annotations).
std::vector<IdlStruct> ParseIdl(const std::string& text) {
  std::vector<IdlStruct> out;
  const std::string clean = StripComments(text);
  const std::regex struct_re(R"(struct\s+(\w+)\s*\{([^}]*)\})");
  const std::regex member_re(R"(^\s*(?:@key\s+)?([A-Za-z_][\w ]*?)\s+(\w+)\s*(\[\s*\d+\s*\])?\s*$)");
  for (std::sregex_iterator it(clean.begin(), clean.end(), struct_re), end; it != end; ++it) {
    IdlStruct s;
    s.name = (*it)[1];
    std::string body = (*it)[2];
    std::istringstream members(body);
    std::string member;
    while (std::getline(members, member, ';')) {
      if (member.find_first_not_of(" \t\r\n") == std::string::npos) continue;
      std::smatch m;
      std::string one = std::regex_replace(member, std::regex(R"(\s+)"), " ");
      if (!std::regex_match(one, m, member_re)) {
        ADD_FAILURE() << "struct " << s.name << ": cannot parse member '" << one << "'";
        continue;
      }
      IdlField f;
      f.type = m[1];
      f.name = m[2];
      if (!f.name.empty() && f.name[0] == '_') f.name = f.name.substr(1);  // IDL escaped identifier
      f.array = m[3].matched;
      s.fields.push_back(f);
    }
    out.push_back(s);
  }
  return out;
}

/// Differences between an IDL struct and a proto message, one line each ("" = they agree).
std::string Compare(const IdlStruct& idl, const Descriptor* proto) {
  std::ostringstream diff;
  std::vector<IdlField> expected;
  for (const auto& f : idl.fields) {
    if (kOmitted.count(idl.name + "." + f.name) == 0) expected.push_back(f);
  }
  std::vector<const FieldDescriptor*> actual;
  for (int i = 0; i < proto->field_count(); ++i) actual.push_back(proto->field(i));
  std::sort(actual.begin(), actual.end(),
            [](const FieldDescriptor* a, const FieldDescriptor* b) { return a->number() < b->number(); });
  std::set<std::string> idl_names, proto_names;
  for (const auto& f : expected) idl_names.insert(f.name);
  for (const auto* f : actual) proto_names.insert(f->name());
  for (const auto& n : idl_names) {
    if (proto_names.count(n) == 0) diff << idl.name << "." << n << ": in the IDL, not in the proto\n";
  }
  for (const auto& n : proto_names) {
    if (idl_names.count(n) == 0) diff << idl.name << "." << n << ": in the proto, not in the IDL\n";
  }
  if (!diff.str().empty()) return diff.str();
  static const std::map<std::string, FieldDescriptor::CppType> kScalar = {
      {"boolean", FieldDescriptor::CPPTYPE_BOOL},
      {"double", FieldDescriptor::CPPTYPE_DOUBLE},
      {"float", FieldDescriptor::CPPTYPE_FLOAT},
      {"octet", FieldDescriptor::CPPTYPE_UINT32},
      {"unsigned short", FieldDescriptor::CPPTYPE_UINT32},
      {"unsigned long", FieldDescriptor::CPPTYPE_UINT32},
      {"unsigned long long", FieldDescriptor::CPPTYPE_UINT64},
      {"short", FieldDescriptor::CPPTYPE_INT32},
      {"long", FieldDescriptor::CPPTYPE_INT32},
      {"long long", FieldDescriptor::CPPTYPE_INT64},
      {"string", FieldDescriptor::CPPTYPE_STRING}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const IdlField& f = expected[i];
    const FieldDescriptor* p = actual[i];
    const std::string where = idl.name + "." + f.name;
    if (p->name() != f.name) {
      diff << where << ": field " << i << " is '" << p->name() << "' in the proto (order differs)\n";
      continue;
    }
    if (f.array != p->is_repeated()) diff << where << ": array in one, not in the other\n";
    auto scalar = kScalar.find(f.type);
    if (scalar != kScalar.end()) {
      if (p->cpp_type() != scalar->second) {
        diff << where << ": IDL " << f.type << " but proto " << p->type_name() << "\n";
      }
    } else if (p->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE || p->message_type()->name() != f.type) {
      diff << where << ": IDL struct " << f.type << " but proto " << p->type_name() << "\n";
    }
  }
  return diff.str();
}

std::string SourceDir() {
  const char* dir = std::getenv("SWARMTRACK_SOURCE_DIR");
  return dir != nullptr ? dir : SWARMTRACK_TEST_SOURCE_DIR;
}

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

// Touch one generated type of each file so the linker keeps their descriptors in the pool.
void LinkAll() {
  (void)wire::MessageHeader::descriptor();
  (void)wire::VehicleState::descriptor();
  (void)wire::Consensus::descriptor();
  (void)wire::GroundTruth::descriptor();
  (void)wire::ShotAssignment::descriptor();
}

TEST(ProtoMirror, EveryIdlStructHasAMatchingProtoMessageAndViceVersa) {
  LinkAll();
  const std::filesystem::path idl_dir = std::filesystem::path(SourceDir()) / "idl" / "swarmtrack" / "msg";
  const std::filesystem::path proto_dir = std::filesystem::path(SourceDir()) / "proto" / "swarmtrack" / "msg";
  ASSERT_TRUE(std::filesystem::is_directory(idl_dir)) << idl_dir;
  std::set<std::string> idl_stems, proto_stems;
  for (const auto& e : std::filesystem::directory_iterator(idl_dir)) {
    if (e.path().extension() == ".idl") idl_stems.insert(e.path().stem().string());
  }
  for (const auto& e : std::filesystem::directory_iterator(proto_dir)) {
    if (e.path().extension() == ".proto") proto_stems.insert(e.path().stem().string());
  }
  EXPECT_EQ(idl_stems, proto_stems) << "one .proto per .idl";
  ASSERT_GE(idl_stems.size(), 4u);
  std::set<std::string> omitted_seen;
  int structs = 0;
  for (const auto& stem : idl_stems) {
    const auto* file = DescriptorPool::generated_pool()->FindFileByName("swarmtrack/msg/" + stem + ".proto");
    ASSERT_NE(file, nullptr) << stem << ".proto is not compiled in";
    const auto parsed = ParseIdl(ReadFile(idl_dir / (stem + ".idl")));
    std::set<std::string> idl_names;
    for (const auto& s : parsed) {
      ++structs;
      idl_names.insert(s.name);
      const Descriptor* d = file->FindMessageTypeByName(s.name);
      if (d == nullptr) {
        ADD_FAILURE() << stem << ".proto has no message " << s.name;
        continue;
      }
      EXPECT_EQ(Compare(s, d), "") << stem;
      for (const auto& f : s.fields) {
        const std::string key = s.name + "." + f.name;
        if (kOmitted.count(key) != 0) {
          omitted_seen.insert(key);
          EXPECT_EQ(d->FindFieldByName(f.name), nullptr) << key << " is listed as omitted but exists";
        }
      }
    }
    for (int i = 0; i < file->message_type_count(); ++i) {
      EXPECT_EQ(idl_names.count(file->message_type(i)->name()), 1u)
          << stem << ".proto has message " << file->message_type(i)->name() << " that " << stem << ".idl lacks";
    }
  }
  EXPECT_EQ(structs, 18);  // keep in step with the IDL: a struct added on one side fails above
  for (const auto& [key, why] : kOmitted) EXPECT_EQ(omitted_seen.count(key), 1u) << key << " (" << why << ") is stale";
}

// The comparison itself catches one-sided changes (so the test above cannot pass vacuously).
TEST(ProtoMirror, ComparisonDetectsAFieldAddedOnOneSide) {
  LinkAll();
  const std::string idl = R"(
    module swarmtrack { module msg {
    @final
    struct VehicleState {
      @key unsigned long vehicle;  // c
      MessageHeader header;
      unsigned long long step;
      double position[3];
      double velocity[3];
      double yaw_rad;
      octet mode;
      boolean has_centre;
      double orbit_centre[2];
    };
    }; };)";
  auto parsed = ParseIdl(idl);
  ASSERT_EQ(parsed.size(), 1u);
  const Descriptor* d = wire::VehicleState::descriptor();
  EXPECT_EQ(Compare(parsed[0], d), "");
  // A field added to the IDL only.
  auto extra = parsed[0];
  extra.fields.push_back({"double", "battery_v", false});
  EXPECT_NE(Compare(extra, d).find("battery_v: in the IDL, not in the proto"), std::string::npos);
  // A field added to the proto only (a descriptor built with one more field).
  google::protobuf::FileDescriptorProto file;
  d->file()->CopyTo(&file);
  google::protobuf::DescriptorPool pool;
  google::protobuf::FileDescriptorProto header;
  wire::MessageHeader::descriptor()->file()->CopyTo(&header);
  ASSERT_NE(pool.BuildFile(header), nullptr);
  for (auto& m : *file.mutable_message_type()) {
    if (m.name() == "VehicleState") {
      auto* f = m.add_field();
      f->set_name("battery_v");
      f->set_number(50);
      f->set_type(google::protobuf::FieldDescriptorProto::TYPE_DOUBLE);
      f->set_label(google::protobuf::FieldDescriptorProto::LABEL_OPTIONAL);
    }
  }
  const auto* built = pool.BuildFile(file);
  ASSERT_NE(built, nullptr);
  EXPECT_NE(
      Compare(parsed[0], built->FindMessageTypeByName("VehicleState")).find("battery_v: in the proto, not in the IDL"),
      std::string::npos);
  // A type change.
  auto retyped = parsed[0];
  retyped.fields[2].type = "double";
  EXPECT_NE(Compare(retyped, d).find("VehicleState.step: IDL double"), std::string::npos);
}

// Each schema we embed decodes on its own: a fresh pool builds every file of the set in order
// (dependencies first, nothing missing) and finds the message by its fully qualified name.
TEST(ProtobufSchema, FileDescriptorSetHoldsEveryImport) {
  for (const Descriptor* d : {foxglove::SceneUpdate::descriptor(), foxglove::FrameTransforms::descriptor(),
                              foxglove::PosesInFrame::descriptor(), foxglove::Log::descriptor(),
                              wire::GroundTruth::descriptor(), wire::Consensus::descriptor()}) {
    google::protobuf::FileDescriptorSet set;
    ASSERT_TRUE(set.ParseFromString(FileDescriptorSetOf(d))) << d->full_name();
    google::protobuf::DescriptorPool pool;
    for (const auto& f : set.file()) ASSERT_NE(pool.BuildFile(f), nullptr) << d->full_name() << ": " << f.name();
    EXPECT_NE(pool.FindMessageTypeByName(d->full_name()), nullptr) << d->full_name();
  }
  google::protobuf::FileDescriptorSet scene;
  ASSERT_TRUE(scene.ParseFromString(FileDescriptorSetOf(foxglove::SceneUpdate::descriptor())));
  std::set<std::string> names;
  for (const auto& f : scene.file()) names.insert(f.name());
  EXPECT_EQ(names.count("google/protobuf/timestamp.proto"), 1u);
  EXPECT_EQ(names.count("google/protobuf/duration.proto"), 1u);
  EXPECT_EQ(names.count("foxglove/LinePrimitive.proto"), 1u);
  EXPECT_EQ(scene.file(scene.file_size() - 1).name(), "foxglove/SceneUpdate.proto");
}

// Foxglove reads its schemas by field name: spot-check the names its documentation gives.
TEST(ProtobufSchema, FoxgloveFieldNamesFollowTheDocumentation) {
  auto fields = [](const Descriptor* d) {
    std::vector<std::string> out;
    for (int i = 0; i < d->field_count(); ++i) out.push_back(d->field(i)->name());
    return out;
  };
  EXPECT_EQ(fields(foxglove::SceneUpdate::descriptor()), (std::vector<std::string>{"deletions", "entities"}));
  EXPECT_EQ(fields(foxglove::SceneEntity::descriptor()),
            (std::vector<std::string>{"timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata", "arrows",
                                      "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}));
  EXPECT_EQ(fields(foxglove::Log::descriptor()),
            (std::vector<std::string>{"timestamp", "level", "message", "name", "file", "line"}));
  EXPECT_EQ(fields(foxglove::FrameTransform::descriptor()),
            (std::vector<std::string>{"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"}));
  EXPECT_EQ(fields(foxglove::PosesInFrame::descriptor()), (std::vector<std::string>{"timestamp", "frame_id", "poses"}));
  EXPECT_EQ(foxglove::SceneUpdate::descriptor()->full_name(), "foxglove.SceneUpdate");
}

}  // namespace
}  // namespace swarmtrack::recording
